// rdip train's command line (train_command.cpp runs it): the options as given (TrainArgs), the
// CLI11 options that later checks ask about (TrainOptions), and what turns them into the local
// trainer's config, the training plane's launch and the run's saved command line (--resume).
#pragma once

#include <CLI/CLI.hpp>

#include <cstdint>
#include <string>
#include <vector>

#include "bus/bus.h"
#include "cli/env_options.h"
#include "control/policy_controller.h"
#include "core/result.h"
#include "env/options.h"
#include "plane_launcher.h"
#include "tqc/options.h"
#include "replay/priority.h"
#include "tqc/agent.h"
#include "trainer/local_trainer.h"

namespace rdip::cli::train {

inline constexpr const char* kArgsFile = "train_args.txt";  // a run's saved command line

// The command line as given; to_config() turns it into a TrainConfig.
struct TrainArgs {
  bool local = false;
  int workers = 0;
  bool resume = false;
  std::string run_dir;
  std::int64_t steps = trainer::TrainConfig{}.total_steps;
  int envs = trainer::TrainConfig{}.num_envs;
  std::uint64_t seed = 0;
  std::int64_t learning_starts = trainer::TrainConfig{}.learning_starts;
  double updates_per_step = trainer::TrainConfig{}.updates_per_step;
  std::int64_t buffer = trainer::TrainConfig{}.replay_capacity;
  bool prioritized = false;
  double per_alpha = replay::PriorityOptions{}.alpha;
  double per_beta = replay::PriorityOptions{}.beta0;
  std::int64_t per_beta_updates = replay::PriorityOptions{}.beta_updates;
  double per_eps = replay::PriorityOptions{}.eps;
  // The TQC options (cli/tqc_options.h: the same flags the learner takes); seed is --seed's, bc_weight --bc-weight's.
  tqc::TqcOptions tqc;
  // The environment options (cli/env_options.h: the same flags the workers take).
  EnvArgs env;
  std::string init_from;
  float init_log_std = trainer::TrainConfig{}.init_log_std;
  std::int64_t actor_freeze = 0;
  std::vector<std::string> demos;
  double demo_fraction = trainer::TrainConfig{}.demo_fraction;
  bool lqr_catch = false;
  control::PolicyControllerOptions catching;
  std::vector<int> catch_targets = trainer::TrainConfig{}.catch_targets;
  double checkpoint_every = trainer::TrainConfig{}.checkpoint_every_s;
  double progress_every = trainer::TrainConfig{}.progress_every_s;
  int update_threads = trainer::TrainConfig{}.update_threads;  // may change on --resume (the same bits)
  // The DDS training plane (--workers) only.
  bus::BusOptions bus;  // bus/cli.h: --domain, --qos-file, --participant-profile, --discovery-server, --security
  int publish_every = 100;
};

struct TrainOptions {
  CLI::Option* steps = nullptr;
  CLI::Option* checkpoint_every = nullptr;
  CLI::Option* progress_every = nullptr;
  CLI::Option* update_threads = nullptr;
  std::vector<CLI::Option*> bus;  // the plane's bus options: only with --workers; a --resume may change them
  std::vector<CLI::Option*> run_shaping;  // options a resumed run takes from its saved command
  std::vector<CLI::Option*> per;          // --per-*: only with --prioritized
  std::vector<CLI::Option*> catching;     // --catch-*: only with --lqr-catch
  CLI::Option* demo_fraction = nullptr;    // only with --demos
  CLI::Option* bc_weight = nullptr;        // only with --demos
  std::vector<CLI::Option*> near_target;   // --target-start-*: only with --start-at-target (env_options.h)
  CLI::Option* init_log_std = nullptr;     // only with --init-from
  std::vector<CLI::Option*> plane;         // the bus options and --publish-every: only with --workers
};

// Declares every option of `rdip train` on `c`, each bound to its field of `a`.
TrainOptions add_options(CLI::App* c, TrainArgs& a);

Result<trainer::TrainConfig> to_config(const TrainArgs& a);

// Reads the saved command line of a run and parses it as given then.
Result<TrainArgs> saved_args(const std::string& run_dir);

// The run's command line for --resume; through the encoders with the rate estimate named even
// when it was the default (so that a later default does not change a resumed run).
Status save_args(const std::string& run_dir, const std::vector<std::string>& argv, const TrainArgs& a);

PlaneLaunch to_launch(const TrainArgs& a);

// One option against another, named both (each alone is checked as it is parsed); empty when none.
std::string cross_option_problem(const TrainArgs& a);

}  // namespace rdip::cli::train
