// `rdip train --workers N`: the whole training plane on this machine. Starts the replay buffer,
// the learner and N simulation workers as their own processes (binaries beside `rdip`, or in
// $RDIP_SERVICE_DIR), each in its own process group and logging to RUN_DIR/logs/NAME.log;
// restarts a worker or the buffer that dies (the buffer restores its snapshot and log, a worker
// its counters), and the learner from its last checkpoint (a crash loop, 3 deaths within 120 s,
// stops the run saying what to do); shows progress
// from the plane's metrics; on SIGINT/SIGTERM stops the workers, then the learner (checkpoint),
// then the buffer (snapshot). The run ends when the learner reports the step budget done.
// RUN_DIR/plane.pids lists "NAME PID" of the running services (rewritten on every change).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "bus/bus.h"
#include "cli/env_options.h"
#include "control/policy_controller.h"
#include "tqc/options.h"

namespace rdip::cli {

// What the launcher passes on to the services (from `rdip train`'s options).
struct PlaneLaunch {
  int workers = 1;
  bool resume = false;
  std::string run_dir;
  // Every service's bus (bus/cli.h: bus_argv), identity aside: with DDS-Security
  // (docs/security.md) the services join as the roles buffer, learner and worker of the folder
  // `rdip security init` made, the launcher's own reader as monitor.
  bus::BusOptions bus;
  std::int64_t steps = 0;
  int envs = 16;
  std::uint64_t seed = 0;
  std::int64_t learning_starts = 0;
  double updates_per_step = 1;
  std::int64_t buffer = 1'000'000;
  bool prioritized = false;  // the buffer samples prioritized (replay/priority.h)
  double per_alpha = 0.6, per_beta = 0.4, per_eps = 1e-6;
  std::int64_t per_beta_updates = 1'000'000;
  tqc::TqcOptions tqc;  // to the learner as cli/tqc_options.h spells it (the seed is `seed`)
  EnvArgs env;  // to the workers as cli/env_options.h spells it (ep_encoding and rate_scale also to the learner)
  bool lqr_catch = false;  // the workers run the deployed controller's catch (control::BatchCatch)
  control::PolicyControllerOptions catching;
  std::vector<int> catch_targets{0, 1, 2, 3};
  std::string catch_params_path;  // the catch's LQR designed on this YAML (empty: Table 2)
  std::int64_t candidate_every = 0;  // the learner's candidates (learner.h); 0: none
  double checkpoint_every = 300, progress_every = 10;
  std::string resume_command;  // what a stopped run is continued with; empty: rdip train --resume --run-dir RUN_DIR
  int publish_every = 100;
  int update_threads = 1;  // the learner's (learner --update-threads)
};

struct Report;  // monitor.h

// For a caller that drives the plane itself (rdip make-policy's TQC stage): where the plane's
// messages go, what it is told about the plane's progress, and whether it owns the signals.
struct PlaneHooks {
  std::string who;                              // its errors' first word; empty: rdip train
  std::function<void(const std::string&)> say;  // the plane's messages; empty: stdout
  // Every ~0.5 s with the plane's latest reports, instead of the progress lines on stdout
  // (plane_progress.csv is still written); false stops the plane as a signal does, and the run
  // ends without the closing line (the caller says what happened).
  std::function<bool(const std::vector<Report>&)> on_poll;
  bool handle_signals = true;  // false: SIGINT/SIGTERM stay the caller's (its on_poll stops the plane)
};

// Runs the plane to the end or to a signal; returns the exit status (cli.h). `before_start` runs
// once the launch is validated, before any directory is made or process started; false aborts.
// What is wrong with DDS-Security folder `dir` for the plane (every role's files: buffer,
// learner, worker and the launcher's monitor; with a discovery server, that they do not go
// together), each naming the file or option; empty when fine.
std::vector<std::string> plane_security_problems(const std::string& dir, const std::string& discovery_server);

int run_plane(const PlaneLaunch& launch, const std::function<bool()>& before_start, const PlaneHooks& hooks = {});

}  // namespace rdip::cli
