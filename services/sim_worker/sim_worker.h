// services/sim_worker: one simulation worker of the training plane. Steps a libs/env BatchEnv
// with the latest policy the learner published (tqc::Agent::act with the actor's weights,
// stochastic as in `rdip train --local`; uniform random actions before the first version),
// publishes its transitions in TransitionBatch samples of up to publish_batch transitions, and
// statistics (WorkerStats) every stats_every_s.
// Policy versions: the chunks (idl::PolicyWeights, TRANSIENT_LOCAL) are assembled as they
// arrive; a complete newer version is applied at the next step at which an episode of the batch
// ends (auto-reset desynchronises the instances, so "between episodes" is per batch step), and
// each TransitionBatch carries the version its actions came from (a batch never mixes versions).
// With lqr_catch the environment receives the deployed controller's action (the LQR where the
// catch holds) and the batch the policy's; the CVODE check sees what the environment received.
// The CVODE check (model/cvode_check.h) runs on a fraction cvode_fraction of episodes (chosen at
// their start, on instance 0 .. n-1 alike) over their first cvode_seconds; its divergence goes
// into WorkerStats, with the reference's own estimated error and whether it could judge RK4.
// Seeds: instance i of worker k draws from Rng(seed + k * envs + i); exploration from
// seed + k ^ a constant.
// Delivery (delivery.h): each batch is kept until the buffer acknowledges it and sent again when
// the buffer restarts; on stopping the worker waits up to ack_wait_s for the last ones.
// Counters (issue 27): with state_path the steps and episodes are saved there before each
// WorkerStats that shows them and resumed from it at start, so that a restarted worker's counts
// go on from where they were (they never go back; max_steps then counts over its processes).
// Thread-safety: run() on one thread; stop() from any thread or a signal handler.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "bus/bus.h"
#include "control/policy_controller.h"
#include "core/result.h"
#include "delivery_counts.h"
#include "env/options.h"

namespace rdip::sim_worker {

struct WorkerConfig {
  bus::BusOptions bus;
  int index = 0;                 // k: name "sim_worker/k", seeds
  env::EnvOptions env;           // env.seed is the run's seed; instance seeds derive from it
  int num_envs = 16;
  std::vector<int> actor_hidden{256, 256};
  int publish_batch = 256;       // transitions per TransitionBatch
  double cvode_fraction = 0.01;  // of episodes
  double cvode_seconds = 2.0;    // of each checked episode
  double stats_every_s = 1.0;
  std::int64_t max_steps = 0;    // stop after this many transitions; 0: run until stopped
  std::string state_path;        // the counters across restarts; empty: none
  int max_unacked = 128;         // batches sent and not yet acknowledged, at most
  double resend_after_s = 3.0;   // without an acknowledgement: send the unacknowledged again
  double ack_wait_s = 5.0;       // on stopping, for the last acknowledgements
  // The deployed controller in the loop (control::BatchCatch, as rdip train --local
  // --lqr-catch): the LQR acts wherever an instance's catch switch is on, toward catch_targets;
  // the batches carry the policy's own action.
  bool lqr_catch = false;
  control::PolicyControllerOptions catch_options;
  std::vector<int> catch_targets{0, 1, 2, 3};

  std::string name() const { return "sim_worker/" + std::to_string(index); }
  std::vector<std::string> validate() const;
};

struct WorkerSummary {
  std::uint64_t steps = 0, episodes = 0;
  std::uint32_t policy_version = 0;
  DeliveryCounts delivery;  // of this process
};

class SimWorker {
 public:
  static Result<std::unique_ptr<SimWorker>> create(const WorkerConfig& config);
  ~SimWorker();
  Result<WorkerSummary> run();
  void stop() { stop_.store(true); }

  struct Impl;

 private:
  explicit SimWorker(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
  std::atomic<bool> stop_{false};
};

}  // namespace rdip::sim_worker
