// `rdip train --local`: one process, no DDS. Batched environments act with the current policy,
// transitions go to the replay store, TQC updates run at a fixed ratio of updates per
// transition, and the run directory receives progress, checkpoints and the exported policy.
// The reference the distributed training plane is measured against.
//
// Run directory:
//   progress.csv    one row per progress interval (see ProgressRow)
//   agent.ckpt      the TQC checkpoint (tqc/agent.h)
//   trainer.state   environments, exploration generator, counters and the replay store (with its
//                   priorities when prioritized)
//   policy.rdpol    the deterministic policy (docs/policy_format.md), at every checkpoint and at the end
//   policies/policy-<updates>.rdpol   the same, kept from every checkpoint (keep_policies): single
//                   checkpoints swing by whole cells of the transition matrix, so the policy to
//                   ship is chosen by evaluating them (docs/training.md)
// Checkpoints are written every checkpoint_every_s, when stop() is called (after the current
// step's updates), and at the end; the pair (agent.ckpt, trainer.state) is written whole beside
// the last one and renamed over it (tqc::save_checkpoint_pair), so a crash at any point leaves a
// whole pair; trainer.state carries the update count it belongs with, and resume refuses a pair
// that disagrees.
// Thread-safety: run() on one thread; stop() from any thread or a signal handler (it only sets
// an atomic flag).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "control/policy_controller.h"
#include "core/result.h"
#include "env/options.h"
#include "policy/policy.h"
#include "replay/priority.h"
#include "tqc/options.h"

namespace rdip::trainer {

struct TrainConfig {
  // Bounds before allocation (issue 27), as the plane's services have them (sim_worker's
  // environments, the replay buffer's capacity).
  static constexpr int kMaxEnvs = 4096;
  static constexpr std::int64_t kMaxReplayCapacity = std::int64_t{1} << 28;

  env::EnvOptions env;
  tqc::TqcOptions tqc;             // obs_size and act_size are filled in from the environment
  int num_envs = 16;
  std::int64_t total_steps = 2'000'000;   // environment transitions
  std::int64_t learning_starts = 10'000;  // transitions with uniform random actions first
  double updates_per_step = 1.0;          // TQC updates per transition after learning_starts
  std::int64_t replay_capacity = 1'000'000;
  // Prioritized replay (replay/priority.h) when per.enabled; beta anneals over agent updates.
  replay::PriorityOptions per;
  std::string run_dir;
  // A new run may start from another run's agent (its agent.ckpt, or a run directory holding
  // one): the networks, targets, optimiser state and entropy coefficient, with an empty replay
  // store and the environment of this config. Its actions come from the loaded policy from the
  // first step; updates start after learning_starts transitions. Empty: a fresh agent.
  // A policy file (.rdpol, what `rdip train` exports and policies/ ships) instead gives the
  // actor only (tqc::init_actor: its log-std rows at init_log_std) with fresh critics and
  // tqc.initial_alpha: how training continues when only the exported policy is left.
  std::string init_from;
  float init_log_std = -2.0f;
  // For the first actor_freeze updates of the run only the critics learn (the actor and alpha
  // stay), so that fresh critics learn the loaded policy's value before it follows them (with
  // init_from a policy file only: its agent counts updates from 0, also on resume).
  std::int64_t actor_freeze = 0;
  // The deployed controller in the loop (control::PolicyController's rule): wherever an
  // instance's catch switch is on, the LQR (designed on Table 2, at the agent period, as the
  // controller service's) acts instead of the policy. The replay store keeps the policy's own
  // action for those steps, which the environment then ignored: to the critic, the catch is part
  // of the environment, so the policy learns what the deployed controller needs of it: bring the
  // pendulums into the catch region. The switches are checkpointed (trainer.state 3), so a run
  // resumes mid-episode exactly.
  bool lqr_catch = false;
  control::PolicyControllerOptions catch_options;
  // The targets the catch acts for (EP0..EP3); toward the others the policy acts alone, so it
  // keeps holding those itself (the catch for all four trains a policy that leaves every hold to
  // the LQR: docs/training.md, run J).
  std::vector<int> catch_targets = {0, 1, 2, 3};
  // Demonstrations (trainer/demos.h files, e.g. from `rdip-lab demos`): demo_fraction of every
  // minibatch is drawn from them (RLPD's symmetric sampling is 0.5). They must come from this
  // environment (Demos::mismatch); they are read at every start, not checkpointed: a resumed
  // run reads the files again as they are then (grown, if `rdip-lab demos --append` added to
  // them). Not with prioritized replay. tqc.bc_weight > 0 adds
  // behaviour cloning toward them to the actor's loss (tqc/bc.h).
  std::vector<std::string> demos;
  double demo_fraction = 0.25;
  bool keep_policies = true;
  // Every candidate_every transitions (at the first step at or past each multiple; 0: never)
  // run() hands the deterministic policy to its candidate callback (e.g. to score it):
  // at step counts, not wall time, so a resumed run hands over the same ones.
  std::int64_t candidate_every = 0;
  double checkpoint_every_s = 300;
  double progress_every_s = 10;
  int return_window = 100;  // episodes in the running mean return
  // Threads of each TQC update (tqc::Agent::set_threads: the critics side by side). The bits do
  // not depend on it, so a run may resume with another count.
  int update_threads = 1;
  static constexpr int kMaxUpdateThreads = 64;

  std::vector<std::string> validate() const;
};

struct ProgressRow {
  double wall_s = 0;
  std::int64_t steps = 0, episodes = 0, updates = 0;
  double mean_return = 0;  // over the last return_window episodes (NaN before the first)
  double critic_loss = 0, actor_loss = 0, alpha = 0, q_mean = 0, entropy = 0;
  double bc_error = 0;  // with behaviour cloning: mean ||a - a_demo||^2 (0: none)
  double updates_per_s = 0, steps_per_s = 0;  // over the last interval
  std::int64_t nonfinite = 0;
  static std::string csv_header();
  // Runs written before bc_error was a column: their rows, so that a resumed one stays one table.
  static std::string csv_header_without_bc();
  std::string csv(bool with_bc = true) const;
  std::string line() const;  // the human progress line
};

struct TrainSummary {
  std::int64_t steps = 0, episodes = 0, updates = 0;
  double mean_return = 0;
  bool stopped_early = false;
  double wall_s = 0;
};

// The first file of a training run (local or on the plane: checkpoint, state, progress, saved
// options, policy, snapshot) in `run_dir`, or empty: a new run writes into none of them.
std::string run_file_in(const std::string& run_dir);

class LocalTrainer {
 public:
  // Errors: invalid config (every problem), a run directory that cannot be made or that holds a
  // run's files (not resume), and for resume a missing or mismatching checkpoint, or a total of
  // steps the run already has.
  static Result<LocalTrainer> create(const TrainConfig& config, bool resume);
  ~LocalTrainer();
  LocalTrainer(LocalTrainer&&) noexcept;
  LocalTrainer& operator=(LocalTrainer&&) noexcept;

  // A candidate (TrainConfig::candidate_every): the policy, transitions and updates so far;
  // true stops the run there (checkpointed, as stop()); an error ends run() with it at once,
  // without a checkpoint (so a resume comes back to that candidate).
  using CandidateFn = std::function<Result<bool>(const policy::Policy&, std::int64_t steps, std::int64_t updates)>;
  // Trains until total_steps or stop(). `on_progress` receives every progress row.
  Result<TrainSummary> run(const std::function<void(const ProgressRow&)>& on_progress = {},
                           const CandidateFn& on_candidate = {});
  // Async-signal-safe: sets an atomic flag that run() checks every environment step.
  void stop();

  struct Impl;

 private:
  explicit LocalTrainer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace rdip::trainer
