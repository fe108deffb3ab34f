// services/learner: the training plane's learner. TQC (libs/tqc Agent) fed by the replay
// buffer through a credit stream: it keeps `prefetch` SampleBatch requested ahead (one
// SampleRequest credit per batch consumed; a reset credit at start and whenever no batch came for
// request_timeout_s), runs one update per batch, publishes the actor's weights every
// publish_every updates as a new policy version (chunked PolicyWeights, TRANSIENT_LOCAL), and
// LearnerMetrics every metrics_every_s. The buffer's rate limiter paces it against the workers.
// A prioritized buffer's SampleBatch carries transition ids and importance weights: the update
// is then weighted and the samples' TD errors go back to the buffer as a PriorityUpdate (the
// buffer decides; the learner follows what each batch carries).
// Run directory: agent.ckpt, learner.state (policy version and counters; the pair written whole
// and renamed, tqc::save_checkpoint_pair; one whose update counts disagree is refused on resume),
// learner.args (the options that shape the run, run_options: a resume with other values is
// refused, naming the option; a run without the file takes those given), policy.rdpol; written every
// checkpoint_every_s and when stopped; candidates/ (candidate_every). Stops by itself once the buffer reports total_steps
// transitions inserted (0: never) or after max_updates (0: never).
// Thread-safety: run() on one thread; stop() from any thread or a signal handler.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "bus/bus.h"
#include "core/result.h"
#include "core/run_options.h"
#include "tqc/options.h"

namespace rdip::learner {

struct LearnerConfig {
  bus::BusOptions bus;
  std::string name = "learner";
  tqc::TqcOptions tqc;           // obs_size required (10 scalar EP, 13 one-hot)
  std::string run_dir;
  bool resume = false;
  int publish_every = 100;       // updates per policy version
  int prefetch = 8;              // batches requested ahead
  double checkpoint_every_s = 300;
  double metrics_every_s = 1;
  double request_timeout_s = 2;
  std::int64_t total_steps = 0;  // stop once the buffer holds this many inserts; 0: never
  std::int64_t max_updates = 0;  // 0: never
  int update_threads = 1;        // of each TQC update (tqc::Agent::set_threads: the same bits on any count)
  // Every candidate_every transitions inserted (at the first batch at or past each multiple;
  // 0: never) the policy is also written as run_dir/candidates/candidate-<multiple, 11
  // digits>.rdpol, once per multiple (a file already there stays: a restart from an older
  // checkpoint does not replace it), whole (renamed into place): rdip make-policy --workers
  // scores them.
  std::int64_t candidate_every = 0;
  // For the exported policy.rdpol (docs/policy_format.md).
  bool ep_one_hot = false;
  float rate_scale = 1.0f;
  float u_max = 50.0f;
  // The options that shape the run, by their command-line names (core/run_options.h): saved in
  // learner.args, compared on resume. Empty: nothing saved or compared.
  std::vector<RunOption> run_options;
  std::string may_change = "only --total-steps, --max-updates, --checkpoint-every, --metrics-every, --publish-every, "
                           "--prefetch, --candidate-every, --update-threads, --name and the bus options may change";

  std::vector<std::string> validate() const;
};

struct LearnerSummary {
  std::int64_t updates = 0;
  std::uint32_t policy_version = 0;
  std::uint64_t inserted = 0;  // the buffer's count at the last batch
  bool done = false;           // reached total_steps or max_updates
};

class Learner {
 public:
  // Errors: invalid config, a run directory that holds a run (without resume) or nothing to
  // resume, a checkpoint that does not match, bus failures.
  static Result<std::unique_ptr<Learner>> create(const LearnerConfig& config);
  ~Learner();
  Result<LearnerSummary> run();
  void stop() { stop_.store(true); }

  struct Impl;

 private:
  explicit Learner(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
  std::atomic<bool> stop_{false};
};

}  // namespace rdip::learner
