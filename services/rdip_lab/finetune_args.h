// The arguments of `rdip-lab finetune` (finetune_command.cpp) and what its two run loops (ES and APG
// there, SHAC in finetune_shac.cpp) share: parameter copies and the run's files.
#pragma once

#include <cstdint>
#include <filesystem>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/binary_io.h"
#include "core/run_options.h"
#include "cli/deployed_path.h"
#include "es/es.h"
#include "eval/evaluator.h"
#include "policy/policy.h"

namespace rdip::cli {

struct FinetuneArgs {
  std::string policy, out;
  es::EsOptions es;
  int iterations = 200;
  int episodes = 32;             // per evaluation of a perturbation
  int episode_steps = 600;
  double at_equilibrium = 0.25;  // of the training episodes, at rest near an equilibrium
  double at_target = 0.0;        // of the training episodes, near their own target (recoveries)
  double target_rate = 0.5;      // those starts' rates within +- this [rad/s]
  bool lqr_catch = false;
  DeployedPathArgs path;         // the sensing path of the training episodes and the validation
  double param_spread = 0.0;     // the training episodes' parameters off by up to this share
  int validate_every = 10;
  int validate_episodes = 400;
  std::uint64_t validate_seed = 777000001;
  bool resume = false;
  std::string keep = "best";     // best: the best validation so far; last: the last validated iterate
  std::string method = "es";     // es: evolution strategies; apg: the analytic gradient; shac: with a critic
  double adjoint_clip = 0.0;     // apg: cap on each episode's adjoint norm (0: exact)
  // shac (libs/apg/shac.h): --episodes run side by side, each --episode-steps long
  int window = 100;              // agent steps per update
  int warmup = 2000;             // critic-only iterations before the actor learns
  double actor_lr = 1e-5;
  double critic_lr = 3e-4;
  double gamma = 0.99;
  // What shapes the run (core/run_options.h; a run through the encoders with its rate estimate
  // resolved) and the start policy's checksum. Saved in OUT.args by a new run and compared with
  // it on --resume. Left out: --resume, --iterations, --threads and --out.
  std::vector<RunOption> run_options;
};

// OUT.args: the run's options (FinetuneArgs::run_options; core/run_options.h).
inline std::string args_path(const FinetuneArgs& a) { return a.out + ".args"; }

inline bool save_run_options(const FinetuneArgs& a) { return save_run_options(args_path(a), a.run_options).ok(); }

// On --resume: the first option whose value differs from the run's saved one (empty when none).
// A run that predates OUT.args takes the options given (and saves them then), its rate estimate
// named when through the encoders: the default was the difference before session 14.
inline std::string resumed_options_problem(const FinetuneArgs& a) {
  const auto saved = load_run_options(args_path(a));
  if (!saved && a.path.encoders && a.path.rates.empty())
    return "--resume: '" + args_path(a) + "' is missing (a run from before it was saved): name the run's rate "
           "estimate with --rates (the default was the difference before session 14, the observer since)";
  if (!saved) return "";
  return run_options_difference(*saved, a.run_options, args_path(a), "only --iterations and --threads may change");
}

// What is wrong with OUT and the state file before a run starts (empty when nothing): a new run
// writes over neither, and --resume needs the state.
inline std::string run_files_problem(const FinetuneArgs& a, const std::string& state_path) {
  if (!a.resume)
    for (const std::string& p : {a.out, state_path, a.out + ".csv", args_path(a)})
      if (std::filesystem::exists(p)) return "'" + p + "' exists: give another --out, or --resume";
  if (a.resume && !std::filesystem::exists(state_path)) return "--resume: no state '" + state_path + "' to resume from";
  if (a.resume) return resumed_options_problem(a);
  return "";
}

// On --resume: the validation reward of the policy OUT holds.
inline Result<double> validation_of_kept(const FinetuneArgs& a, const eval::EvalOptions& check) {
  auto kept = policy::Policy::load(a.out);
  if (!kept) return Error{kept.message()};
  return eval::mean_return(*kept, check, a.validate_seed);
}

// OUT written as `kept`, its notes the start policy's followed by `note`.
inline Status save_kept(const policy::Policy& start, policy::Policy kept, const std::string& note,
                        const std::string& out) {
  kept.set_notes(start.info().notes + (start.info().notes.empty() ? "" : "\n") + note);
  return kept.save(out);
}

}  // namespace rdip::cli
