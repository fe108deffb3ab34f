#include "scenario.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

namespace rdip::scenario {

namespace {

struct Parser {
  std::string source;
  std::vector<std::string> problems;

  void unknown_keys(const YAML::Node& n, const std::string& where, std::set<std::string> allowed) {
    std::set<std::string> seen;
    for (const auto& kv : n) {
      const std::string k = kv.first.as<std::string>();
      if (!allowed.count(k)) problems.push_back(where + ": unknown key '" + k + "'");
      if (!seen.insert(k).second) problems.push_back(where + ": key '" + k + "' given twice");
    }
  }
  std::optional<double> number(const YAML::Node& n, const std::string& key, const std::string& where,
                               double lo, double hi, bool required) {
    const YAML::Node v = n[key];
    if (!v) {
      if (required) problems.push_back(where + "." + key + " is required");
      return std::nullopt;
    }
    double d;
    try {
      d = v.as<double>();
    } catch (const YAML::Exception&) {
      problems.push_back(where + "." + key + " must be a number");
      return std::nullopt;
    }
    if (!(d >= lo && d <= hi) || !std::isfinite(d)) {
      std::ostringstream s;
      s << where << "." << key << " = " << d << " is outside [" << lo << ", " << hi << "]";
      problems.push_back(s.str());
      return std::nullopt;
    }
    return d;
  }
  std::optional<int> ep(const YAML::Node& n, const std::string& key, const std::string& where, bool required) {
    auto d = number(n, key, where, 0, 3, required);
    if (!d) return std::nullopt;
    if (*d != std::floor(*d)) {
      problems.push_back(where + "." + key + " must be an integer EP 0..3");
      return std::nullopt;
    }
    return static_cast<int>(*d);
  }
};

}  // namespace

Result<Scenario> load_scenario(const std::string& path) {
  std::ifstream f(path);
  if (!f) return Error{"cannot read scenario file '" + path + "'"};
  std::stringstream ss;
  ss << f.rdbuf();
  return parse_scenario(ss.str(), path);
}

Result<Scenario> parse_scenario(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    return Error{source + ": not valid YAML: " + e.what()};
  }
  if (!root.IsMap()) return Error{source + ": a scenario is a YAML map (name, duration, events, checks)"};
  Parser p{source, {}};
  Scenario s;
  try {
    p.unknown_keys(root, "scenario", {"name", "description", "duration", "initial_state", "events", "checks"});
    if (root["name"]) s.name = root["name"].as<std::string>();
    else p.problems.push_back("scenario.name is required");
    if (root["description"]) s.description = root["description"].as<std::string>();
    if (auto d = p.number(root, "duration", "scenario", 0.1, 3600, true)) s.duration = *d;
    if (const auto is = root["initial_state"]) {
      if (!is.IsSequence() || is.size() != 6) {
        p.problems.push_back("scenario.initial_state must be [theta, alpha, beta, dtheta, dalpha, dbeta]");
      } else {
        double v[6];
        for (std::size_t i = 0; i < 6; ++i) v[i] = is[i].as<double>();
        if (std::all_of(v, v + 6, [](double x) { return std::isfinite(x); }))
          s.initial_state = model::State{v[0], v[1], v[2], v[3], v[4], v[5]};
        else
          p.problems.push_back("scenario.initial_state must be finite numbers");
      }
    }
    const auto ev = root["events"];
    if (ev && !ev.IsSequence()) p.problems.push_back("scenario.events must be a list");
    for (std::size_t i = 0; ev && ev.IsSequence() && i < ev.size(); ++i) {
      const std::string where = "events[" + std::to_string(i) + "]";
      const YAML::Node n = ev[i];
      if (!n.IsMap()) { p.problems.push_back(where + " must be a map"); continue; }
      p.unknown_keys(n, where, {"at", "target", "impulse", "estop"});
      Event e;
      if (auto a = p.number(n, "at", where, 0, s.duration, true)) e.at = *a;
      e.target = p.ep(n, "target", where, false);
      if (const auto im = n["impulse"]) {
        p.unknown_keys(im, where + ".impulse", {"dalpha", "dbeta"});
        e.impulse_dalpha = p.number(im, "dalpha", where + ".impulse", -50, 50, false);
        e.impulse_dbeta = p.number(im, "dbeta", where + ".impulse", -50, 50, false);
        if (!e.impulse_dalpha && !e.impulse_dbeta) p.problems.push_back(where + ".impulse needs dalpha or dbeta");
      }
      if (n["estop"]) e.estop = n["estop"].as<bool>();
      if (!e.target && !n["impulse"] && !e.estop) p.problems.push_back(where + " does nothing: give target, impulse or estop");
      s.events.push_back(e);
    }
    std::stable_sort(s.events.begin(), s.events.end(), [](const Event& a, const Event& b) { return a.at < b.at; });
    const auto ch = root["checks"];
    if (ch && !ch.IsSequence()) p.problems.push_back("scenario.checks must be a list");
    for (std::size_t i = 0; ch && ch.IsSequence() && i < ch.size(); ++i) {
      const std::string where = "checks[" + std::to_string(i) + "]";
      const YAML::Node n = ch[i];
      if (!n.IsMap()) { p.problems.push_back(where + " must be a map"); continue; }
      Check c;
      const std::string kind = n["kind"] ? n["kind"].as<std::string>() : "";
      // Each kind's own keys: a stay has a duration, a reach or recover a window and a hold.
      if (kind == "quiet")
        p.unknown_keys(n, where + " (quiet)", {"name", "kind", "from", "duration", "max_std", "max_rate_rms"});
      else if (kind == "stay")
        p.unknown_keys(n, where + " (stay)", {"name", "kind", "target", "from", "duration", "tolerance"});
      else if (kind == "recover")
        p.unknown_keys(n, where + " (recover)", {"name", "kind", "target", "after", "within", "hold", "tolerance"});
      else
        p.unknown_keys(n, where + " (" + kind + ")", {"name", "kind", "target", "from", "within", "hold", "tolerance"});
      if (kind == "reach") c.kind = Check::Kind::kReach;
      else if (kind == "stay") c.kind = Check::Kind::kStay;
      else if (kind == "recover") c.kind = Check::Kind::kRecover;
      else if (kind == "quiet") c.kind = Check::Kind::kQuiet;
      else p.problems.push_back(where + ".kind must be reach, stay, recover or quiet (got '" + kind + "')");
      const bool quiet = c.kind == Check::Kind::kQuiet;
      c.name = n["name"] ? n["name"].as<std::string>()
                         : quiet ? std::string("quiet") : kind + " EP" + (n["target"] ? n["target"].as<std::string>() : "?");
      if (quiet) {
        if (auto m = p.number(n, "max_std", where, 0.0, 1e4, true)) c.max_std = *m;
        c.max_rate_rms = p.number(n, "max_rate_rms", where, 0.0, 1e7, false);
      } else if (auto t = p.ep(n, "target", where, true)) {
        c.target = *t;
      }
      const char* start_key = c.kind == Check::Kind::kRecover ? "after" : "from";
      if (auto f = p.number(n, start_key, where, 0, s.duration, true)) c.from = *f;
      if (c.kind == Check::Kind::kStay || quiet) {
        if (auto d = p.number(n, "duration", where, 0.001, s.duration, true)) c.duration = *d;
        if (c.from + c.duration > s.duration + 1e-9) p.problems.push_back(where + ": from + duration is past the scenario's end");
      } else {
        if (auto w = p.number(n, "within", where, 0.001, s.duration, true)) c.within = *w;
        if (auto h = p.number(n, "hold", where, 0.0, s.duration, false)) c.hold = *h;
      }
      if (!quiet)
        if (auto t = p.number(n, "tolerance", where, 1e-4, 3.2, false)) c.tolerance = *t;
      s.checks.push_back(c);
    }
  } catch (const YAML::Exception& e) {
    p.problems.push_back(std::string("malformed value: ") + e.what());
  }
  if (!p.problems.empty()) return Error{source + ": " + join_problems(p.problems)};
  return s;
}

double ep_error(const model::State& x, int ep) {
  const model::Target t = model::target_angles(static_cast<model::Equilibrium>(ep));
  return std::max(std::abs(model::wrap_angle(x.alpha - t.alpha)), std::abs(model::wrap_angle(x.beta - t.beta)));
}

namespace {

// The input over [from, from + duration]: its standard deviation and the rms of its change
// between consecutive samples over the window's mean sample period (the recorded stamps of two
// States can lie microseconds apart: per-pair periods would blow the rate up).
CheckResult evaluate_quiet(const Check& c, const std::vector<Sample>& run) {
  CheckResult r;
  r.name = c.name;
  double sum = 0, sum2 = 0, step2 = 0, first = 0, last = 0;
  std::size_t n = 0;
  const Sample* prev = nullptr;
  for (const auto& s : run) {
    if (s.t < c.from || s.t > c.from + c.duration) continue;
    sum += s.u, sum2 += s.u * s.u, ++n;
    if (prev) step2 += (s.u - prev->u) * (s.u - prev->u);
    if (!prev) first = s.t;
    last = s.t;
    prev = &s;
  }
  const double mean = n ? sum / static_cast<double>(n) : 0.0;
  const double sd = n ? std::sqrt(std::max(0.0, sum2 / static_cast<double>(n) - mean * mean)) : 0.0;
  const double period = n > 1 ? (last - first) / static_cast<double>(n - 1) : 0.0;
  const double rate_rms = period > 0 ? std::sqrt(step2 / static_cast<double>(n - 1)) / period : 0.0;
  r.passed = n > 1 && sd <= c.max_std && (!c.max_rate_rms || rate_rms <= *c.max_rate_rms);
  char limit[48] = "";
  if (c.max_rate_rms) std::snprintf(limit, sizeof limit, " (at most %.3g)", *c.max_rate_rms);
  char buf[240];
  std::snprintf(buf, sizeof buf, "u std %.3g rad/s^2 (at most %.3g), mean %.3g, rate rms %.3g rad/s^3%s over %zu samples in [%.2f, %.2f] s",
                sd, c.max_std, mean, rate_rms, limit, n, c.from, c.from + c.duration);
  r.detail = buf;
  return r;
}

}  // namespace

CheckResult evaluate(const Check& c, const std::vector<Sample>& run) {
  if (c.kind == Check::Kind::kQuiet) return evaluate_quiet(c, run);
  CheckResult r;
  r.name = c.name;
  char buf[200];
  if (c.kind == Check::Kind::kStay) {
    double worst = 0.0;
    std::size_t n = 0;
    for (const auto& s : run)
      if (s.t >= c.from && s.t <= c.from + c.duration) worst = std::max(worst, ep_error(s.x, c.target)), ++n;
    r.passed = n > 0 && worst <= c.tolerance;
    std::snprintf(buf, sizeof buf, "worst error %.4f rad (tolerance %.4f) over %zu samples in [%.2f, %.2f] s",
                  worst, c.tolerance, n, c.from, c.from + c.duration);
    r.detail = buf;
    return r;
  }
  // reach / recover: the first time t in [from, from + within] after which the error stays inside
  // the tolerance for `hold` seconds.
  const double deadline = c.from + c.within;
  std::optional<double> entered;
  double best = 1e9;
  for (std::size_t i = 0; i < run.size(); ++i) {
    const auto& s = run[i];
    if (s.t < c.from) continue;
    if (s.t > deadline) break;
    best = std::min(best, ep_error(s.x, c.target));
    bool ok = true;
    bool covered = false;
    for (std::size_t j = i; j < run.size() && run[j].t <= s.t + c.hold; ++j) {
      if (ep_error(run[j].x, c.target) > c.tolerance) { ok = false; break; }
      covered = run[j].t >= s.t + c.hold - 0.02;
    }
    if (ok && (covered || c.hold == 0)) { entered = s.t; break; }
  }
  r.passed = entered.has_value();
  if (entered)
    std::snprintf(buf, sizeof buf, "inside %.4f rad of EP%d %.3f s after %.2f s and held %.2f s", c.tolerance,
                  c.target, *entered - c.from, c.from, c.hold);
  else
    std::snprintf(buf, sizeof buf, "not inside %.4f rad of EP%d for %.2f s by %.2f s (closest %.4f rad)",
                  c.tolerance, c.target, c.hold, deadline, best);
  r.detail = buf;
  return r;
}

}  // namespace rdip::scenario
