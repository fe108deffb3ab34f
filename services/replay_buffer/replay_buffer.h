// services/replay_buffer: the training plane's replay buffer. Takes TransitionBatch from the
// workers, validates every transition (sizes, finiteness, |action| <= 1, |observation| <=
// obs_limit, terminal 0/1: a bad one is counted and never stored), keeps them in a
// replay::ReplayStore ring, and answers learners' credits (SampleRequest) with uniformly sampled
// SampleBatch, paced by a samples-per-insert rate limiter (rate_limiter.h). With
// per.enabled it samples prioritized (replay/priority.h): each SampleBatch carries the ids and
// importance weights (beta annealed over the prioritized batches it has served), and the
// learners' PriorityUpdate messages set the priorities (ids overwritten since are skipped).
// Snapshots the store (priorities included) and its counters to `snapshot_path` every
// snapshot_every_s (or once the log holds log_max_mb) and when stopped, and restores it on start
// when the file exists. With a snapshot path every stored batch is also logged beside it and
// acknowledged to its worker (idl::InsertAck) once synced (ingest_log.h): a SIGKILL loses no
// acknowledged transition.
// Thread-safety: run() on one thread; stop() from any thread or a signal handler (atomic flag;
// run() notices within 20 ms).
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "bus/bus.h"
#include "core/result.h"
#include "rate_limiter.h"
#include "replay/priority.h"

namespace rdip::idl {
class TransitionBatch;
}

namespace rdip::replay_buffer {

struct BufferConfig {
  bus::BusOptions bus;
  std::string name = "replay_buffer";
  int obs_size = 10;
  int act_size = 1;
  std::int64_t capacity = 1'000'000;
  double obs_limit = 1e4;  // |observation entry| above this is out of range
  RateLimiterOptions rate;
  replay::PriorityOptions per;  // prioritized sampling when per.enabled
  std::string snapshot_path;  // empty: no snapshots
  double snapshot_every_s = 300;
  std::int64_t log_max_mb = 1024;  // a snapshot once the log since the last one holds this much
  double stats_every_s = 1;
  std::uint64_t seed = 0;

  std::vector<std::string> validate() const;
};

// Which transitions of a batch may be stored; the rest are counted by kind.
struct BatchCheck {
  int size = 0;                   // transitions the batch claims (reward.size())
  std::vector<std::uint8_t> ok;   // per transition; empty when the whole batch is malformed
  std::uint64_t out_of_range = 0;
  std::uint64_t nonfinite = 0;
};
BatchCheck check_batch(const idl::TransitionBatch& b, int obs_size, int act_size, double obs_limit);

struct BufferSummary {
  std::uint64_t size = 0, inserted = 0, rejected_nonfinite = 0, rejected_range = 0, sampled = 0;
  std::uint64_t snapshots = 0;
  std::uint64_t priorities_applied = 0, priorities_stale = 0, priority_updates_refused = 0;
};

class ReplayBuffer {
 public:
  // Errors: invalid config, a snapshot of another layout or capacity, bus failures.
  static Result<std::unique_ptr<ReplayBuffer>> create(const BufferConfig& config);
  ~ReplayBuffer();
  Result<BufferSummary> run();
  void stop() { stop_.store(true); }

  struct Impl;

 private:
  explicit ReplayBuffer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
  std::atomic<bool> stop_{false};
};

}  // namespace rdip::replay_buffer
