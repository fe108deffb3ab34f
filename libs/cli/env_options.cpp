#include "cli/env_options.h"

#include <cmath>
#include <filesystem>

#include "cli/deployed_path.h"
#include "cli/option_pairs.h"
#include "core/command_line.h"
#include "core/format.h"
#include "model/params.h"

namespace rdip::cli {

namespace {

std::string exact(double x) { return format_number(x, 17); }  // a double's exact value

}  // namespace

EnvCliOptions add_env_options(CLI::App& app, EnvArgs& a) {
  EnvCliOptions t;
  auto add = [&](CLI::Option* o) { return t.all.push_back(o->capture_default_str()), o; };
  add(app.add_option("--ep-encoding", a.ep_encoding, "Target EP in the observation: scalar (Eq. 13 as printed) or onehot")
          ->check(CLI::IsMember({"scalar", "onehot"})));
  add(app.add_option("--reward", a.reward, "Eq. (16) corrected (ERRATA.md) or printed")->check(CLI::IsMember({"corrected", "printed"})));
  add(app.add_option("--rate-scale", a.rate_scale, "Factor on the rates in the observation")->check(above(0)));
  add(app.add_option("--max-arm-speed", a.max_arm_speed, "Arm speed limit that terminates an episode [rad/s]; 0 disables")
          ->check(finite_at_least(0)));
  add(app.add_option("--start-at-equilibrium", a.start_at_equilibrium,
                     "Fraction of episodes that start at rest near a random equilibrium instead of Eq. (15)")
          ->check(in_range(0, 1)));
  add(app.add_option("--start-at-target", a.start_at_target,
                     "Fraction of episodes that start near their own target (a hold), within --target-start-angle and "
                     "--target-start-rate")
          ->check(in_range(0, 1)));
  t.near_target = {add(app.add_option("--target-start-angle", a.target_start_angle, "With --start-at-target: angle range [rad]")
                           ->check(finite_at_least(0))),
                   add(app.add_option("--target-start-rate", a.target_start_rate, "With --start-at-target: rate range [rad/s]")
                           ->check(finite_at_least(0)))};
  add(app.add_option("--fixed-target", a.fixed_target, "Train toward this EP (0..3) only, for experiments; -1: a random EP every episode")
          ->check(in_range(-1, 3)));
  add(app.add_flag("--encoders", a.encoders, "Observe through the rig's encoders (20000/8192/4096 counts, the bridge's rate estimator)"));
  add(app.add_option("--rates", a.rates,
                     "With --encoders: the bridge's rate estimate, observer (the default, as the bridge's), difference or compensated"));
  add(app.add_option("--latency-ms", a.latency_ms, "The new action takes effect this many ms into each 10 ms step"));
  add(app.add_option("--param-spread", a.param_spread,
                     "Domain randomisation: each parameter times U(1-S, 1+S) per episode (0.1: +-10 %)")
          ->check(interval(0, 1, "[)")));
  add(app.add_option("--episode-steps", a.episode_steps, "Agent steps per episode (10 ms each)")->check(finite_at_least(1)));
  // Absolute, so that a saved command line (rdip train's) or a launched worker finds it from any directory.
  add(app.add_option("--params", a.params_path, "Model parameter YAML (over Table 2)")
          ->transform([](std::string p) { return std::filesystem::absolute(p).string(); }, "", "absolute path"));
  add(app.add_option("--set", a.sets, "NAME=VALUE model parameter override; repeatable"));
  return t;
}

std::vector<std::string> env_argv(const EnvArgs& a) {
  std::vector<std::string> v = {"--ep-encoding", a.ep_encoding, "--reward", a.reward, "--rate-scale", exact(a.rate_scale),
                                "--max-arm-speed", exact(a.max_arm_speed), "--start-at-equilibrium",
                                exact(a.start_at_equilibrium), "--start-at-target", exact(a.start_at_target),
                                "--target-start-angle", exact(a.target_start_angle), "--target-start-rate",
                                exact(a.target_start_rate), "--latency-ms", std::to_string(a.latency_ms),
                                "--param-spread", exact(a.param_spread), "--episode-steps", std::to_string(a.episode_steps)};
  if (a.fixed_target != EnvArgs{}.fixed_target) v.insert(v.end(), {"--fixed-target", std::to_string(a.fixed_target)});
  if (a.encoders) v.push_back("--encoders");
  if (!a.rates.empty()) v.insert(v.end(), {"--rates", a.rates});
  if (!a.params_path.empty()) v.insert(v.end(), {"--params", a.params_path});
  for (const std::string& s : a.sets) v.insert(v.end(), {"--set", s});
  return v;
}

EnvArgs env_args_of(const env::EnvOptions& e) {
  EnvArgs a;
  a.ep_encoding = e.ep_encoding == policy::EpEncoding::kOneHot ? "onehot" : "scalar";
  a.reward = e.reward == env::RewardForm::kPrinted ? "printed" : "corrected";
  a.rate_scale = e.rate_scale;
  a.max_arm_speed = e.limits.max_arm_speed;
  a.start_at_equilibrium = e.start.at_equilibrium;
  a.start_at_target = e.start.at_target;
  a.target_start_angle = e.start.target_angle;
  a.target_start_rate = e.start.target_rate;
  a.fixed_target = e.fixed_target;
  a.encoders = e.encoders.on();
  if (a.encoders) a.rates = env::rate_estimate_name(e.encoders.rates);
  a.latency_ms = static_cast<int>(std::llround(e.latency_steps * e.dt * 1e3));
  a.param_spread = e.param_spread;
  a.episode_steps = e.episode_steps;
  return a;
}

Status apply_env(const EnvArgs& a, env::EnvOptions& e) {
  if (const std::string p = start_shares_problem(a.start_at_equilibrium, a.start_at_target); !p.empty()) return Error{p};
  e.ep_encoding = a.ep_encoding == "onehot" ? policy::EpEncoding::kOneHot : policy::EpEncoding::kScalar;
  e.reward = a.reward == "printed" ? env::RewardForm::kPrinted : env::RewardForm::kCorrected;
  e.rate_scale = a.rate_scale;
  e.limits.max_arm_speed = a.max_arm_speed;
  e.start.at_equilibrium = a.start_at_equilibrium;
  e.start.at_target = a.start_at_target;
  e.start.target_angle = a.target_start_angle;
  e.start.target_rate = a.target_start_rate;
  e.fixed_target = a.fixed_target;
  // The deployed path as rdip evaluate, demos and finetune spell and check it.
  DeployedPathArgs path;
  path.encoders = a.encoders, path.rates = a.rates, path.latency_ms = a.latency_ms;
  if (Status s = apply_deployed_path(path, e); !s) return s;
  e.param_spread = a.param_spread;
  e.episode_steps = a.episode_steps;
  auto params = model::params_from_options(a.params_path, a.sets, e.params);
  if (!params) return Error{params.message()};
  e.params = *params;
  return Status::Ok();
}

}  // namespace rdip::cli
