// The replay buffer's durability (issue 27): every batch it stores is appended to a segment log
// beside the snapshot (replay/segment_log.h), and acknowledged to its worker (idl::InsertAck) only
// once the log has synced it. A SIGKILL of the buffer therefore loses no acknowledged batch: a
// restart loads the snapshot and replays the log's segments after it, exactly (the transitions,
// the counts and every worker's acknowledged batches; the priorities set since the snapshot and
// the sampling counters are not logged: a replayed transition gets the largest priority, as a
// new one does).
// Batches are stored in each worker process's order, each once (SourceTable): a worker sends
// again what was never acknowledged, and a batch stored already is counted as resent, not stored
// twice. Without a log path (no snapshot) a batch is acknowledged as soon as it is stored.
// Not thread-safe: the buffer's run thread owns it (the log's own thread only writes and syncs).
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/binary_io.h"
#include "core/result.h"
#include "replay/segment_log.h"

namespace rdip::idl {
class TransitionBatch;
}

namespace rdip::replay_buffer {

// What the buffer holds of one worker (by name): the batches of its latest process stored, and
// the transitions of all its processes.
struct SourceState {
  std::uint64_t epoch = 0;        // the worker process's (TransitionBatch.epoch)
  std::uint64_t batches = 0;      // of that process: seq 0 .. batches - 1 stored
  std::uint64_t transitions = 0;  // stored, all its processes
};

enum class Admit { kStore, kResent, kAhead };  // store it; stored already; an earlier one is missing

class SourceTable {
 public:
  // Epoch 0 (unsequenced) is always stored; a new epoch from its first batch (seq 0) on.
  Admit admit(const std::string& worker, std::uint64_t epoch, std::uint64_t seq) const;
  void stored(const std::string& worker, std::uint64_t epoch, std::uint64_t seq, std::uint64_t transitions);
  const std::map<std::string, SourceState>& all() const { return sources_; }
  const SourceState* find(const std::string& worker) const;
  void set(const std::string& worker, const SourceState& s) { sources_[worker] = s; }
  void save(BinaryWriter& w) const;
  Status load(BinaryReader& r);

 private:
  std::map<std::string, SourceState> sources_;
};

// One stored batch as the log holds it: its worker, epoch and seq, and `count` rows of
// obs[O], act[A], reward, next_obs[O], terminal (0 or 1), all float32.
struct LoggedBatch {
  std::string worker;
  std::uint64_t epoch = 0, seq = 0;
  std::uint32_t count = 0;
  int obs_size = 0, act_size = 0;
  const float* rows = nullptr;  // count * (2 * obs_size + act_size + 2)
};

struct RestoreSummary {
  std::uint64_t segments = 0, batches = 0, transitions = 0, torn_bytes = 0;
};

class IngestLog {
 public:
  // `base`: the snapshot path (segments are base.log.N); empty: no log.
  IngestLog(std::string base, int obs_size, int act_size);

  Admit admit(const idl::TransitionBatch& b) const;
  // After the rows of `b` marked in `ok` were stored (`stored` of them): logs them, and notes the
  // acknowledgement due once they are durable.
  void stored(const idl::TransitionBatch& b, const std::vector<std::uint8_t>& ok, std::uint64_t stored);
  // Takes in what the log has synced; returns the workers whose acknowledgement advanced.
  std::vector<std::string> advance();
  const SourceTable& acknowledged() const { return acked_; }
  std::uint64_t acknowledged_transitions() const { return acked_transitions_; }
  bool durable() const { return !base_.empty(); }
  std::uint64_t log_bytes() const { return log_ ? log_->bytes() : 0; }
  Status error() const { return log_ ? log_->error() : Status::Ok(); }

  // A snapshot: begin_snapshot() syncs the log and starts a new segment, whose number the
  // snapshot saves with save_sources(); after the snapshot is written, end_snapshot() removes
  // the segments before it. Without a log both are no-ops (segment 0).
  Result<std::uint64_t> begin_snapshot();
  void end_snapshot(std::uint64_t first_segment);
  void save_sources(BinaryWriter& w) const { stored_.save(w); }
  Status load_sources(BinaryReader& r);
  // Replays the segments from `first_segment` on (every segment when no snapshot was loaded),
  // calling `store` for each batch, then opens the next segment for writing. `inserted`: the
  // transitions the snapshot held.
  Result<RestoreSummary> restore(std::uint64_t first_segment, std::uint64_t inserted,
                                 const std::function<std::uint64_t(const LoggedBatch&)>& store);

 private:
  std::string base_;
  int obs_size_, act_size_;
  std::unique_ptr<replay::SegmentLog> log_;
  SourceTable stored_, acked_;
  std::uint64_t acked_transitions_ = 0;
  struct Due {
    std::uint64_t ticket;
    std::string worker;
    SourceState state;
    std::uint64_t transitions;
  };
  std::deque<Due> due_;
};

}  // namespace rdip::replay_buffer
