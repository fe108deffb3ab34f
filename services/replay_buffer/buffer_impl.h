// The replay buffer's state and its steps (replay_buffer.h), shared by replay_buffer.cpp (ingest,
// sampling, statistics, the run loop) and buffer_snapshot.cpp (the snapshot and the restore).
// Private to the service.
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <set>
#include <string>

#include <unistd.h>

#include "bus/heartbeat.h"
#include "core/binary_io.h"
#include "core/rng.h"
#include "fastdds/healthPubSubTypes.h"
#include "fastdds/trainPubSubTypes.h"
#include "ingest_log.h"
#include "replay/replay_store.h"
#include "replay_buffer.h"

namespace rdip::replay_buffer {

using clock = std::chrono::steady_clock;
inline double seconds_since(clock::time_point t) { return std::chrono::duration<double>(clock::now() - t).count(); }

struct ReplayBuffer::Impl {
  BufferConfig cfg;
  bus::Participant participant;
  bus::Reader<idl::TransitionBatch> transitions;
  bus::Reader<idl::SampleRequest> requests;
  bus::Reader<idl::PriorityUpdate> priority_updates;
  bus::Writer<idl::SampleBatch> batches;
  bus::Writer<idl::BufferStats> stats_writer;
  bus::Writer<idl::Heartbeat> health;
  bus::Writer<idl::InsertFlow> flow;
  bus::Writer<idl::InsertAck> acks;
  replay::ReplayStore store;
  IngestLog log;
  std::uint64_t log_first_segment = 0;  // of the snapshot loaded or written last
  RateLimiter limiter;
  Rng rng;
  std::set<std::string> misfit_said_;  // workers whose misfit batches were reported (ingest)
  struct Credit {
    std::uint32_t batch_size = 0;
    std::uint64_t credits = 0;
    std::uint64_t seq = 0;
  };
  std::map<std::string, Credit> credit;
  idl::BufferStats stats;
  std::uint64_t heartbeats = 0;
  std::uint64_t prioritized_batches = 0;  // served, all time: beta anneals over it
  // Names this process in prioritized batches: a PriorityUpdate of another epoch answers a batch
  // of an earlier buffer process, whose ids may since name other transitions.
  const std::uint64_t epoch =
      static_cast<std::uint64_t>(bus::monotonic_ns()) ^ (static_cast<std::uint64_t>(::getpid()) << 40);
  replay::Batch batch;

  Impl(const BufferConfig& c, bus::Participant p, bus::Reader<idl::TransitionBatch> t, bus::Reader<idl::SampleRequest> r,
       bus::Reader<idl::PriorityUpdate> pu, bus::Writer<idl::SampleBatch> b, bus::Writer<idl::BufferStats> s,
       bus::Writer<idl::Heartbeat> h, bus::Writer<idl::InsertFlow> f, bus::Writer<idl::InsertAck> a,
       replay::ReplayStore st)
      : cfg(c), participant(std::move(p)), transitions(std::move(t)), requests(std::move(r)),
        priority_updates(std::move(pu)), batches(std::move(b)), stats_writer(std::move(s)), health(std::move(h)),
        flow(std::move(f)), acks(std::move(a)), store(std::move(st)), log(c.snapshot_path, c.obs_size, c.act_size),
        limiter(c.rate), rng(c.seed ^ 0xb0ffe5) {
    stats.buffer(cfg.name);
    stats.capacity(static_cast<std::uint64_t>(cfg.capacity));
    stats.prioritized(cfg.per.enabled);
  }

  void save(BinaryWriter& w, std::uint64_t first_segment) const;
  Status load(const std::string& path);
  Status snapshot();
  void ingest(const idl::TransitionBatch& b);
  // A logged batch back into the store (restore): its rows were checked when first received.
  std::uint64_t restore_batch(const LoggedBatch& b);
  void publish_ack(const std::string& worker);
  void refuse(const std::string& learner, std::uint64_t seq, const std::string& why);
  void on_request(const idl::SampleRequest& q);
  // Prioritized replay: the TD errors of a batch this buffer served set its transitions' priorities.
  void on_priorities(const idl::PriorityUpdate& u);
  // Sends what credits and the rate limiter allow; true when it sent anything.
  bool serve();
  void publish(double interval_s, std::uint64_t inserted_before, std::uint64_t sampled_before, bool stopping);
};

// The snapshot, when there is one, then the log's segments after it (ingest_log.h).
Status restore(ReplayBuffer::Impl& m);

}  // namespace rdip::replay_buffer
