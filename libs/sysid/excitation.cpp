#include "sysid/excitation.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <vector>

#include "core/constants.h"
#include "core/format.h"

namespace rdip::sysid {

namespace {


const char* kind_name(Excitation::Kind k) {
  switch (k) {
    case Excitation::Kind::kNone: return "none";
    case Excitation::Kind::kSine: return "sine";
    case Excitation::Kind::kFreeSwing: return "free-swing";
  }
  return "?";
}

// Doublet k (0-based) of the free-swing program: pulse width (k+1) T, then `rest`.
double doublet_length(const Excitation& e, int k) { return 4.0 * (k + 1) * e.pulse + e.rest; }

}  // namespace

std::vector<std::string> Excitation::validate() const {
  std::vector<std::string> p;
  auto in = [&](const char* name, double v, double lo, double hi) {
    if (!(v >= lo && v <= hi))
      p.push_back(std::string(name) + " must be in [" + format_number(lo) + ", " + format_number(hi) + "], got " +
                  format_number(v));
  };
  in("amplitude", amplitude, 0, 1000);
  in("frequency", frequency, 0.01, 50);
  in("duration", duration, 0, 3600);
  in("pulse", pulse, 0.001, 10);
  in("rest", rest, 0, 3600);
  in("lead", lead, 0, 3600);
  if (repeats < 1 || repeats > 100) p.push_back("repeats must be in [1, 100], got " + std::to_string(repeats));
  return p;
}

Result<Excitation> parse_excitation(std::string_view spec) {
  std::istringstream in{std::string(spec)};
  std::string word;
  Excitation e;
  if (!(in >> word)) return Error{"excitation: empty spec (give none, sine or free-swing)"};
  if (word == "none") {
    e.kind = Excitation::Kind::kNone;
    e.duration = 10.0;
  } else if (word == "sine") {
    e.kind = Excitation::Kind::kSine;
    e.amplitude = 10.0;
    e.rest = 3.0;
  } else if (word == "free-swing") {
    e.kind = Excitation::Kind::kFreeSwing;
  } else {
    return Error{"excitation: unknown kind '" + word + "' (none, sine, free-swing)"};
  }
  std::vector<std::string> seen;
  while (in >> word) {
    const auto eq = word.find('=');
    if (eq == std::string::npos) return Error{"excitation: '" + word + "' is not KEY=VALUE"};
    const std::string key = word.substr(0, eq), value = word.substr(eq + 1);
    if (std::find(seen.begin(), seen.end(), key) != seen.end()) return Error{"excitation: " + key + " is given twice"};
    seen.push_back(key);
    char* end = nullptr;
    const double v = std::strtod(value.c_str(), &end);
    if (value.empty() || *end != '\0' || !std::isfinite(v))
      return Error{"excitation: " + key + "='" + value + "' is not a number"};
    if (key == "repeats" && !(v >= 1 && v <= 100)) return Error{"excitation: repeats must be in [1, 100], got " + value};
    if (key == "amplitude") e.amplitude = v;
    else if (key == "frequency") e.frequency = v;
    else if (key == "duration") e.duration = v;
    else if (key == "pulse") e.pulse = v;
    else if (key == "rest") e.rest = v;
    else if (key == "lead") e.lead = v;
    else if (key == "repeats" && v == std::floor(v)) e.repeats = static_cast<int>(v);
    else if (key == "repeats") return Error{"excitation: repeats must be a whole number, got " + value};
    else return Error{"excitation: unknown key '" + key + "' (amplitude, frequency, duration, pulse, rest, repeats, lead)"};
  }
  if (auto p = e.validate(); !p.empty()) return Error{"excitation: " + join_problems(p)};
  return e;
}

std::string to_string(const Excitation& e) {
  std::string s = kind_name(e.kind);
  auto kv = [&](const char* k, double v) { s += std::string(" ") + k + "=" + format_number(v); };
  switch (e.kind) {
    case Excitation::Kind::kNone: kv("duration", e.duration); break;
    case Excitation::Kind::kSine:
      kv("amplitude", e.amplitude), kv("frequency", e.frequency), kv("duration", e.duration), kv("rest", e.rest);
      break;
    case Excitation::Kind::kFreeSwing:
      kv("amplitude", e.amplitude), kv("pulse", e.pulse), kv("rest", e.rest), kv("repeats", e.repeats);
      break;
  }
  kv("lead", e.lead);
  return s;
}

double excitation_duration(const Excitation& e) {
  switch (e.kind) {
    case Excitation::Kind::kNone: return e.lead + e.duration;
    case Excitation::Kind::kSine: return e.lead + e.duration + e.rest;
    case Excitation::Kind::kFreeSwing: {
      double t = e.lead;
      for (int k = 0; k < e.repeats; ++k) t += doublet_length(e, k);
      return t;
    }
  }
  return 0;
}

double excitation_u(const Excitation& e, double t) {
  t -= e.lead;
  if (t < 0) return 0.0;
  switch (e.kind) {
    case Excitation::Kind::kNone: return 0.0;
    case Excitation::Kind::kSine:
      return t < e.duration ? e.amplitude * std::sin(2 * kPi * e.frequency * t) : 0.0;
    case Excitation::Kind::kFreeSwing:
      for (int k = 0; k < e.repeats; ++k) {
        const double w = (k + 1) * e.pulse;  // +A for w, -A for 2w, +A for w: back at rest, in place
        if (t < w) return e.amplitude;
        if (t < 3 * w) return -e.amplitude;
        if (t < 4 * w) return e.amplitude;
        t -= doublet_length(e, k);
        if (t < 0) return 0.0;
      }
      return 0.0;
  }
  return 0.0;
}

double excitation_peak_speed(const Excitation& e) {
  switch (e.kind) {
    case Excitation::Kind::kNone: return 0.0;
    // theta' = A/(2 pi f) (1 - cos): largest 2A/(2 pi f) when the sine runs half a period or more.
    case Excitation::Kind::kSine: {
      const double w = 2 * kPi * e.frequency;
      const double phase = std::min(w * e.duration, kPi);
      return e.amplitude / w * (1 - std::cos(phase));
    }
    case Excitation::Kind::kFreeSwing: return e.amplitude * e.repeats * e.pulse;
  }
  return 0.0;
}

namespace {

// The rest t falls in (as excitation_rest) and when it began, in program time [s].
struct Rest { int index = -1; double begun = 0; };
Rest rest_at(const Excitation& e, double t) {
  if (t < e.lead) return {};
  switch (e.kind) {
    case Excitation::Kind::kNone: return {};
    case Excitation::Kind::kSine: {
      const double begun = e.lead + e.duration;
      return t >= begun && t < begun + e.rest ? Rest{0, begun} : Rest{};
    }
    case Excitation::Kind::kFreeSwing: {
      double start = e.lead;  // of doublet k
      for (int k = 0; k < e.repeats; ++k) {
        const double begun = start + 4.0 * (k + 1) * e.pulse;
        if (t < begun) return {};
        if (t < start + doublet_length(e, k)) return {k, begun};
        start += doublet_length(e, k);
      }
      return {};
    }
  }
  return {};
}

}  // namespace

int excitation_rest(const Excitation& e, double t) { return rest_at(e, t).index; }

double ExcitationPlayer::command(double t, double dtheta) {
  const Rest rest = rest_at(e_, t);
  if (rest.index < 0 || rest.index <= released_) return excitation_u(e_, t);
  if (std::abs(dtheta) < kRestSpeed || t - rest.begun >= 0.5 * e_.rest || !std::isfinite(dtheta)) {
    released_ = rest.index;
    return 0.0;
  }
  return std::clamp(-dtheta / kBrakeTau, -e_.amplitude, e_.amplitude);
}

}  // namespace rdip::sysid
