#include "trainer/demos.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>

#include "core/binary_io.h"
#include "core/format.h"
#include "model/params.h"

namespace rdip::trainer {
namespace {
constexpr char kMagic[8] = {'R', 'D', 'I', 'P', 'D', 'E', 'M', 'O'};
constexpr std::uint32_t kVersion = 3;
constexpr std::uint64_t kMaxTransitions = 1ull << 26;
}  // namespace

void Demos::add(const float* o, const float* a, float r, const float* next, bool term, const float* l) {
  obs.insert(obs.end(), o, o + obs_size);
  act.insert(act.end(), a, a + act_size);
  if (l == nullptr) l = a;
  label.insert(label.end(), l, l + act_size);
  reward.push_back(r);
  next_obs.insert(next_obs.end(), next, next + obs_size);
  terminal.push_back(term ? 1.0f : 0.0f);
}

std::uint64_t Demos::checksum() const {
  std::uint64_t h = kFnv1aStart;
  for (const std::vector<float>* v : {&obs, &act, &reward, &next_obs, &terminal, &label})
    h = fnv1a(v->data(), v->size() * sizeof(float), h);
  return h;
}

std::string environment_key(const env::EnvOptions& e) {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "reward=%s\ndt=%.17g\nsubsteps=%d\nu_max=%.17g\nmax_arm_speed=%.17g\nmax_arm_angle=%.17g\n"
                "max_pendulum_speed=%.17g\ntermination_reward=%.17g\nencoders=%d/%d/%d/%d\nlatency_steps=%d\n"
                "param_spread=%.17g\n",
                e.reward == env::RewardForm::kPrinted ? "printed" : "corrected", e.dt, e.substeps, e.u_max,
                e.limits.max_arm_speed, e.limits.max_arm_angle, e.limits.max_pendulum_speed, e.termination_reward,
                e.encoders.counts_theta, e.encoders.counts_alpha, e.encoders.counts_beta,
                e.encoders.on() ? e.encoders.rate_window : 0, e.latency_steps, e.param_spread);
  // A model-based rate estimate only when on, so the form of a demos file without it is as before.
  std::string rates;
  if (e.encoders.on() && e.encoders.rates != env::RateEstimate::kDifference) {
    rates = "rates=";
    rates += env::rate_estimate_name(e.encoders.rates);
    if (e.encoders.rates == env::RateEstimate::kObserver) rates += "/" + format_number(e.encoders.observer.bandwidth, 17);
    rates += "\n";
  }
  // Each parameter's own spread only where one is set, so the key of a file without is as before.
  std::string fields;
  for (std::size_t k = 0; k < e.field_spread.size(); ++k)
    if (e.field_spread[k] > 0)
      fields += "field_spread_" + std::string(model::param_fields()[k].name) + "=" + format_number(e.field_spread[k], 17) + "\n";
  return buf + rates + fields + model::to_yaml(e.params);
}

std::string Demos::form_mismatch(policy::EpEncoding encoding, double other_rate_scale, double other_u_max,
                                 int other_obs_size, int other_act_size, const std::string& whose) const {
  std::string m;
  auto add = [&](const std::string& s) { m += (m.empty() ? "" : "; ") + s; };
  if (obs_size != other_obs_size)
    add("obs_size " + std::to_string(obs_size) + " (" + whose + ": " + std::to_string(other_obs_size) + ")");
  if (ep_encoding != encoding) add("a different EP encoding");
  // The policy file stores its scales as float: equal to 1e-6 relative.
  auto differs = [](double a, double b) { return std::abs(a - b) > 1e-6 * std::max(std::abs(a), std::abs(b)); };
  if (differs(rate_scale, other_rate_scale))
    add("rate_scale " + std::to_string(rate_scale) + " (" + whose + ": " + std::to_string(other_rate_scale) + ")");
  if (differs(u_max, other_u_max))
    add("u_max " + std::to_string(u_max) + " (" + whose + ": " + std::to_string(other_u_max) + ")");
  if (act_size != other_act_size)
    add("act_size " + std::to_string(act_size) + " (" + whose + ": " + std::to_string(other_act_size) + ")");
  return m;
}

std::string Demos::mismatch(const env::EnvOptions& e, int env_obs_size) const {
  std::string m = form_mismatch(e.ep_encoding, e.rate_scale, e.u_max, env_obs_size, 1, "the environment's");
  auto add = [&](const std::string& s) { m += (m.empty() ? "" : "; ") + s; };
  // The first line of the environment keys that differs.
  const std::string here = environment_key(e);
  if (environment != here) {
    std::istringstream a(environment), b(here);
    std::string la, lb;
    for (;;) {
      const bool more_a = static_cast<bool>(std::getline(a, la)), more_b = static_cast<bool>(std::getline(b, lb));
      if (!more_a && !more_b) break;
      if (!more_a) la.clear();
      if (!more_b) lb.clear();
      if (la != lb) {
        add("made with '" + la + "' where this environment has '" + lb + "'");
        break;
      }
    }
  }
  return m;
}

void append_demos(Demos& to, const Demos& from) {
  auto add = [](std::vector<float>& a, const std::vector<float>& b) { a.insert(a.end(), b.begin(), b.end()); };
  add(to.obs, from.obs), add(to.act, from.act), add(to.reward, from.reward), add(to.next_obs, from.next_obs);
  add(to.terminal, from.terminal), add(to.label, from.label);
}

Status save_demos(const std::string& path, const Demos& d) {
  BinaryWriter w;
  for (char c : kMagic) w.put(c);
  w.put<std::uint32_t>(kVersion);
  w.put<std::int32_t>(d.obs_size);
  w.put<std::int32_t>(d.act_size);
  w.put<std::uint32_t>(d.ep_encoding == policy::EpEncoding::kOneHot ? 1u : 0u);
  w.put<double>(d.rate_scale);
  w.put<double>(d.u_max);
  w.put_string(d.notes);
  w.put_string(d.environment);
  w.put<std::uint32_t>(d.labels_only ? 1u : 0u);
  w.put<std::uint64_t>(d.size());
  w.put_array(d.obs.data(), d.obs.size());
  w.put_array(d.act.data(), d.act.size());
  w.put_array(d.reward.data(), d.reward.size());
  w.put_array(d.next_obs.data(), d.next_obs.size());
  w.put_array(d.terminal.data(), d.terminal.size());
  w.put_array(d.label.data(), d.label.size());
  return write_file_atomically(path, w.bytes());
}

Result<Demos> load_demos(const std::string& path) {
  auto bytes = read_file(path);
  if (!bytes) return Error{bytes.message()};
  BinaryReader r(std::move(*bytes), path);
  char magic[8] = {};
  std::uint32_t version = 0, encoding = 0, labels_only = 0;
  std::uint64_t n = 0;
  Demos d;
  bool read = true;
  for (char& c : magic) read = read && r.get(c).ok();
  if (!read || std::memcmp(magic, kMagic, 8) != 0)
    return Error{path + ": not a demonstrations file (no RDIPDEMO header)"};
  Status s = r.get(version);
  if (s && (version < 1 || version > kVersion))
    return Error{path + ": demonstrations format " + std::to_string(version) + ", this build reads 1 to 3"};
  if (s) s = r.get(d.obs_size);
  if (s) s = r.get(d.act_size);
  if (s) s = r.get(encoding);
  if (s) s = r.get(d.rate_scale);
  if (s) s = r.get(d.u_max);
  if (s) s = r.get_string(d.notes);
  if (s && version >= 2) s = r.get_string(d.environment);
  if (s && version >= 3) s = r.get(labels_only);
  if (s) s = r.get(n);
  if (!s) return Error{s.message()};
  if (d.obs_size < 1 || d.obs_size > 64 || d.act_size < 1 || d.act_size > 8 || encoding > 1 || labels_only > 1 ||
      n > kMaxTransitions)
    return Error{path + ": inconsistent header (obs_size " + std::to_string(d.obs_size) + ", act_size " +
                 std::to_string(d.act_size) + ", encoding " + std::to_string(encoding) + ", " + std::to_string(n) +
                 " transitions)"};
  // Before allocating: the transitions the header promises must be in the file (each array's
  // length word aside).
  const std::uint64_t per =
      4ull * (2ull * static_cast<std::uint64_t>(d.obs_size) + (version >= 3 ? 2 : 1) * d.act_size + 2);
  if (n * per > r.left())
    return Error{path + ": truncated: the header says " + std::to_string(n) + " transitions, the file holds fewer"};
  if (version == 1) d.environment = environment_key(env::EnvOptions{});  // all rdip-lab demos made then
  d.labels_only = labels_only == 1;
  d.ep_encoding = encoding == 1 ? policy::EpEncoding::kOneHot : policy::EpEncoding::kScalar;
  const std::size_t no = n * static_cast<std::size_t>(d.obs_size), na = n * static_cast<std::size_t>(d.act_size);
  d.obs.resize(no), d.act.resize(na), d.reward.resize(n), d.next_obs.resize(no), d.terminal.resize(n);
  s = r.get_array(d.obs.data(), no);
  if (s) s = r.get_array(d.act.data(), na);
  if (s) s = r.get_array(d.reward.data(), n);
  if (s) s = r.get_array(d.next_obs.data(), no);
  if (s) s = r.get_array(d.terminal.data(), n);
  if (s && version >= 3) {
    d.label.resize(na);
    s = r.get_array(d.label.data(), na);
  } else {
    d.label = d.act;
  }
  if (!s) return Error{s.message()};
  for (const auto* v : {&d.obs, &d.act, &d.reward, &d.next_obs, &d.terminal, &d.label})
    for (float x : *v)
      if (!std::isfinite(x)) return Error{path + ": holds a non-finite value"};
  return d;
}

}  // namespace rdip::trainer
