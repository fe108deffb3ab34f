// The environment options (libs/env/options.h) on a command line, declared once: `rdip train`
// (both paths), the simulation worker and the launcher's argv for the workers use these
// functions, so a flag cannot be spelled, bounded or defaulted differently on the way from `rdip
// train --workers` to the workers. Adding an option is one edit here (EnvArgs, add_env_options,
// env_argv and apply_env; the round trip in env_options_test.cpp fails until all are done).
//
//   --ep-encoding             ep_encoding          --encoders        encoders (the rig's, rig_encoders())
//   --reward                  reward               --rates           encoders.rates (needs --encoders)
//   --rate-scale              rate_scale           --latency-ms      latency_steps
//   --max-arm-speed           limits.max_arm_speed --param-spread    param_spread
//   --start-at-equilibrium    start.at_equilibrium --episode-steps   episode_steps
//   --start-at-target         start.at_target      --fixed-target    fixed_target
//   --target-start-angle/-rate start.target_*      --params, --set   params (a YAML over Table 2, overrides)
//
// Not here: seed (each binary's own --seed seeds more than the environments), dt, substeps,
// u_max, the other limits, field_spread and the observer's bandwidth (no service takes them).
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

#include "core/result.h"
#include "env/options.h"

namespace rdip::cli {

// The options as given; apply_env() turns them into an env::EnvOptions.
struct EnvArgs {
  std::string ep_encoding = "scalar";  // scalar or onehot
  std::string reward = "corrected";    // corrected or printed
  double rate_scale = env::EnvOptions{}.rate_scale;
  double max_arm_speed = env::Limits{}.max_arm_speed;
  double start_at_equilibrium = env::StartDistribution{}.at_equilibrium;
  double start_at_target = env::StartDistribution{}.at_target;
  double target_start_angle = env::StartDistribution{}.target_angle;
  double target_start_rate = env::StartDistribution{}.target_rate;
  int fixed_target = env::EnvOptions{}.fixed_target;
  bool encoders = false;
  std::string rates;  // with encoders; empty: the bridge's default (the observer)
  int latency_ms = 0;
  double param_spread = env::EnvOptions{}.param_spread;
  int episode_steps = env::EnvOptions{}.episode_steps;
  std::string params_path;  // absolute once parsed; empty: Table 2
  std::vector<std::string> sets;
};

// The options declared, for a caller that lists them (rdip train: the options a --resume takes
// from the run) or checks some against its own (--target-start-*: only with --start-at-target).
struct EnvCliOptions {
  std::vector<CLI::Option*> all;
  std::vector<CLI::Option*> near_target;  // --target-start-angle, --target-start-rate
};

// Declares the options on `app`, each writing its field of `a` (which holds the defaults shown).
EnvCliOptions add_env_options(CLI::App& app, EnvArgs& a);

// The flags that give `a` to add_env_options's parser: every option, --fixed-target only where it
// is not -1 and --encoders, --rates, --params and --set where given. Reals in their exact spelling.
std::vector<std::string> env_argv(const EnvArgs& a);

// The options back from an environment's (for a caller that holds an env::EnvOptions: rdip
// make-policy's plane); params_path and sets are left empty (the caller writes the plant to a
// file), and latency_steps are whole milliseconds of e.dt.
EnvArgs env_args_of(const env::EnvOptions& e);

// Sets every field of `e` that the options carry (the rest, e.g. seed and dt, stay e's), the
// parameters read from --params over e.params then --set; the error names the option. Also the
// check of one option against another: the start shares at most 1, --rates with --encoders.
Status apply_env(const EnvArgs& a, env::EnvOptions& e);

}  // namespace rdip::cli
