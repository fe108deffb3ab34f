#include "replay_buffer.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <map>
#include <set>

#include <unistd.h>

#include "bus/plane.h"
#include "buffer_impl.h"

namespace rdip::replay_buffer {


std::vector<std::string> BufferConfig::validate() const {
  std::vector<std::string> p = bus.validate();
  for (auto& s : rate.validate()) p.push_back("rate limiter: " + s);
  if (obs_size < 1 || obs_size > static_cast<int>(idl::kMaxObsSize))
    p.push_back("obs_size must be in [1, " + std::to_string(idl::kMaxObsSize) + "], got " + std::to_string(obs_size));
  if (act_size < 1 || act_size > static_cast<int>(idl::kMaxActSize))
    p.push_back("act_size must be in [1, " + std::to_string(idl::kMaxActSize) + "], got " + std::to_string(act_size));
  if (capacity < 1 || capacity > (std::int64_t{1} << 28))
    p.push_back("capacity must be in [1, 2^28] transitions, got " + std::to_string(capacity));
  if (!(obs_limit > 0)) p.push_back("obs_limit must be > 0");
  if (per.enabled)
    for (auto& s : per.validate()) p.push_back(s);
  if (!(snapshot_every_s > 0)) p.push_back("snapshot_every_s must be > 0");
  if (log_max_mb < 1 || log_max_mb > (std::int64_t{1} << 20))
    p.push_back("log_max_mb must be in [1, 2^20], got " + std::to_string(log_max_mb));
  if (!(stats_every_s > 0)) p.push_back("stats_every_s must be > 0");
  if (name.empty() || name.size() > 63) p.push_back("name must have 1 to 63 characters");
  if (!snapshot_path.empty()) {
    const auto dir = std::filesystem::path(snapshot_path).parent_path();
    if (!dir.empty() && !std::filesystem::is_directory(dir))
      p.push_back("snapshot_path's folder '" + dir.string() + "' does not exist");
  }
  return p;
}

BatchCheck check_batch(const idl::TransitionBatch& b, int obs_size, int act_size, double obs_limit) {
  BatchCheck c;
  const std::size_t n = b.reward().size();
  c.size = static_cast<int>(n);
  const bool shaped = b.obs_size() == obs_size && b.act_size() == act_size && n <= idl::kMaxTransitionsPerBatch &&
                      b.obs().size() == n * obs_size && b.next_obs().size() == n * obs_size &&
                      b.act().size() == n * act_size && b.terminal().size() == n;
  if (!shaped) {
    c.out_of_range = std::max<std::uint64_t>(n, 1);
    return c;
  }
  c.ok.assign(n, 1);
  for (std::size_t i = 0; i < n; ++i) {
    bool finite = std::isfinite(b.reward()[i]), range = b.terminal()[i] <= 1;
    for (int j = 0; j < obs_size; ++j) {
      const float o = b.obs()[i * obs_size + j], no = b.next_obs()[i * obs_size + j];
      finite = finite && std::isfinite(o) && std::isfinite(no);
      range = range && std::abs(o) <= obs_limit && std::abs(no) <= obs_limit;
    }
    for (int j = 0; j < act_size; ++j) {
      const float a = b.act()[i * act_size + j];
      finite = finite && std::isfinite(a);
      range = range && std::abs(a) <= 1.0f;
    }
    // Non-finite first: a NaN also fails the range tests and is counted once, as non-finite.
    if (!finite) {
      ++c.nonfinite, c.ok[i] = 0;
    } else if (!range) {
      ++c.out_of_range, c.ok[i] = 0;
    }
  }
  return c;
}

void ReplayBuffer::Impl::ingest(const idl::TransitionBatch& b) {
  // Each batch of a worker process once and in order: one sent again after a restart of this
  // buffer (or of the worker's acknowledgement timer) is stored already.
  if (const Admit a = log.admit(b); a != Admit::kStore) {
    if (a == Admit::kResent) stats.batches_resent(stats.batches_resent() + 1);
    if (a == Admit::kAhead) stats.batches_ahead(stats.batches_ahead() + 1);
    return;
  }
  const BatchCheck c = check_batch(b, cfg.obs_size, cfg.act_size, cfg.obs_limit);
  // A worker whose batches do not fit (another observation encoding, a wrong --obs-size) is
  // said once on stderr with both sizes: otherwise it shows only as a count of rejections.
  if (c.ok.empty() && c.out_of_range > 0 && misfit_said_.insert(b.worker().to_string()).second)
    std::fprintf(stderr,
                 "replay_buffer: batches of worker '%s' (obs_size %u, act_size %u) do not fit this buffer's "
                 "--obs-size %d and --act-size %d: refused (check --ep-encoding)\n",
                 b.worker().to_string().c_str(), static_cast<unsigned>(b.obs_size()), static_cast<unsigned>(b.act_size()),
                 cfg.obs_size, cfg.act_size);
  stats.rejected_range(stats.rejected_range() + c.out_of_range);
  stats.rejected_nonfinite(stats.rejected_nonfinite() + c.nonfinite);
  std::uint64_t added = 0;
  const int O = cfg.obs_size, A = cfg.act_size;
  for (std::size_t i = 0; i < c.ok.size(); ++i) {
    if (!c.ok[i]) continue;
    // The store checks finiteness again; check_batch has already counted any such refusal.
    if (store.add(b.obs().data() + i * O, b.act().data() + i * A, b.reward()[i], b.next_obs().data() + i * O,
                  b.terminal()[i] != 0))
      ++added;
  }
  stats.inserted(stats.inserted() + added);
  limiter.inserted(added);
  log.stored(b, c.ok, added);
}

void ReplayBuffer::Impl::publish_ack(const std::string& worker) {
  const SourceState* s = log.acknowledged().find(worker);
  if (!s) return;
  idl::InsertAck a;
  a.worker(worker);
  a.buffer(cfg.name);
  a.buffer_epoch(epoch);
  a.worker_epoch(s->epoch);
  a.batches(s->batches);
  a.transitions(s->transitions);
  a.durable(log.durable());
  a.stamp_ns(bus::monotonic_ns());
  (void)acks.write(a);
}

void ReplayBuffer::Impl::refuse(const std::string& learner, std::uint64_t seq, const std::string& why) {
  idl::SampleBatch sb;
  sb.learner(learner);
  sb.request_seq(seq);
  sb.status(idl::SAMPLE_REFUSED);
  sb.reason(why.substr(0, 255));
  stats.refused_requests(stats.refused_requests() + 1);
  (void)batches.write(sb);
}

void ReplayBuffer::Impl::on_request(const idl::SampleRequest& q) {
  const std::string learner = q.learner().to_string();
  const std::uint64_t n = q.batch_size();
  std::string why;
  if (n < 1 || n > idl::kMaxSampleBatch)
    why = "batch_size " + std::to_string(n) + " is outside [1, " + std::to_string(idl::kMaxSampleBatch) + "]";
  else if (n * cfg.obs_size > 16384 || n * cfg.act_size > 4096)
    why = "batch_size " + std::to_string(n) + " x obs_size " + std::to_string(cfg.obs_size) +
          " exceeds the SampleBatch bound of 16384 floats";
  if (!why.empty()) {
    credit.erase(learner);
    refuse(learner, q.seq(), why);
    return;
  }
  Credit& c = credit[learner];
  c.batch_size = q.batch_size();
  c.credits = q.reset() ? q.credits() : c.credits + q.credits();
  c.seq = q.seq();
}

// Prioritized replay: the TD errors of a batch this buffer served set its transitions' priorities.
void ReplayBuffer::Impl::on_priorities(const idl::PriorityUpdate& u) {
  const std::size_t n = u.ids().size();
  if (!store.prioritized() || u.td_errors().size() != n) {
    stats.priority_updates_refused(stats.priority_updates_refused() + 1);
    return;
  }
  if (u.epoch() != epoch) {
    stats.priorities_stale(stats.priorities_stale() + n);
    return;
  }
  auto applied = store.update_priorities(u.ids().data(), u.td_errors().data(), static_cast<int>(n));
  if (!applied) {
    stats.priority_updates_refused(stats.priority_updates_refused() + 1);
    return;
  }
  stats.priorities_applied(stats.priorities_applied() + *applied);
  stats.priorities_stale(stats.priorities_stale() + (n - *applied));
}

// Sends what credits and the rate limiter allow; true when it sent anything.
bool ReplayBuffer::Impl::serve() {
  bool sent = false, blocked = false;
  for (auto& [learner, c] : credit) {
    while (c.credits > 0) {
      if (store.size() == 0 || !limiter.can_sample(c.batch_size)) {
        blocked = true;
        break;
      }
      if (!store.prioritized()) {
        store.sample(rng, static_cast<int>(c.batch_size), batch);
      } else if (!store.sample_prioritized(rng, static_cast<int>(c.batch_size),
                                           cfg.per.beta(static_cast<std::int64_t>(prioritized_batches)), batch)) {
        blocked = true;  // not reached: the store holds transitions and beta is in [0, 1]
        break;
      }
      idl::SampleBatch sb;
      sb.learner(learner);
      sb.request_seq(c.seq);
      sb.status(idl::SAMPLE_OK);
      sb.size(c.batch_size);
      sb.obs_size(static_cast<std::uint16_t>(cfg.obs_size));
      sb.act_size(static_cast<std::uint16_t>(cfg.act_size));
      sb.buffer_size(store.size());
      sb.inserted(stats.inserted());
      sb.epoch(store.prioritized() ? epoch : 0);
      // Swapped in and out rather than copied: the store's batch buffers are reused.
      auto swap_fields = [&] {
        sb.obs().swap(batch.obs), sb.act().swap(batch.act), sb.reward().swap(batch.reward);
        sb.next_obs().swap(batch.next_obs), sb.terminal().swap(batch.terminal);
        if (store.prioritized()) sb.ids().swap(batch.ids), sb.weights().swap(batch.weights);
      };
      swap_fields();
      const Status s = batches.write(sb);
      swap_fields();
      if (!s) {
        blocked = true;
        break;
      }
      limiter.sampled(c.batch_size);
      stats.sampled(stats.sampled() + c.batch_size);
      if (store.prioritized()) ++prioritized_batches;
      --c.credits;
      sent = true;
    }
  }
  if (blocked) stats.sample_blocked(stats.sample_blocked() + 1);
  return sent;
}

void ReplayBuffer::Impl::publish(double interval_s, std::uint64_t inserted_before, std::uint64_t sampled_before, bool stopping) {
  stats.stamp_ns(bus::monotonic_ns());
  stats.size(store.size());
  const double ins = static_cast<double>(stats.inserted() - inserted_before);
  stats.inserts_per_s(ins / std::max(1e-9, interval_s));
  stats.samples_per_insert(ins > 0 ? static_cast<double>(stats.sampled() - sampled_before) / ins : 0.0);
  stats.log_bytes(log.log_bytes());
  // The count users watch is of acknowledged transitions: a restart restores all of them, so
  // it never goes back.
  idl::BufferStats out = stats;
  out.inserted(log.acknowledged_transitions());
  (void)stats_writer.write(out);
  (void)health.write(bus::next_heartbeat(cfg.name, "replay_buffer", heartbeats, stats.stamp_ns(), stopping));
}

Result<std::unique_ptr<ReplayBuffer>> ReplayBuffer::create(const BufferConfig& c) {
  if (auto p = c.validate(); !p.empty()) return Error{"replay buffer config: " + join_problems(p)};
  auto store = replay::ReplayStore::create({c.obs_size, c.act_size}, static_cast<std::size_t>(c.capacity), c.per);
  if (!store) return Error{store.message()};
  bus::BusOptions bo = c.bus;
  bo.name = c.name;
  auto p = bus::Participant::create(bo);
  if (!p) return Error{p.message()};
  namespace pl = bus::plane;
  auto t = p->reader<idl::TransitionBatch, idl::TransitionBatchPubSubType>(pl::kTransitions, pl::kTransitionsReader);
  auto r = p->reader<idl::SampleRequest, idl::SampleRequestPubSubType>(pl::kSampleRequest, pl::kSampleRequestReader);
  auto pu = p->reader<idl::PriorityUpdate, idl::PriorityUpdatePubSubType>(pl::kPriorityUpdate, pl::kPriorityUpdateReader);
  auto b = p->writer<idl::SampleBatch, idl::SampleBatchPubSubType>(pl::kSampleBatch, pl::kSampleBatchWriter);
  auto s = p->writer<idl::BufferStats, idl::BufferStatsPubSubType>(pl::kBufferStats, pl::kStatsWriter);
  auto h = p->writer<idl::Heartbeat, idl::HeartbeatPubSubType>(pl::kHealth, pl::kStatsWriter);
  auto f = p->writer<idl::InsertFlow, idl::InsertFlowPubSubType>(pl::kInsertFlow, pl::kStatsWriter);
  auto a = p->writer<idl::InsertAck, idl::InsertAckPubSubType>(pl::kInsertAck, pl::kStatsWriter);
  for (const Status& st : {t.status(), r.status(), pu.status(), b.status(), s.status(), h.status(), f.status(), a.status()})
    if (!st) return Error{st.message()};
  auto impl = std::make_unique<Impl>(c, std::move(*p), std::move(*t), std::move(*r), std::move(*pu), std::move(*b),
                                     std::move(*s), std::move(*h), std::move(*f), std::move(*a), std::move(*store));
  if (auto st = restore(*impl); !st) return Error{st.message()};
  return std::unique_ptr<ReplayBuffer>(new ReplayBuffer(std::move(impl)));
}

ReplayBuffer::ReplayBuffer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ReplayBuffer::~ReplayBuffer() = default;

Result<BufferSummary> ReplayBuffer::run() {
  Impl& m = *impl_;
  bus::WaitSet ws;
  ws.attach(m.transitions);
  ws.attach(m.requests);
  ws.attach(m.priority_updates);
  // Batches taken while the rate limiter holds inserts back wait here; the workers stop sending
  // once insert_flow says closed, so this holds a few batches per worker at most.
  std::deque<idl::TransitionBatch> queued;
  bool open = true;
  auto last_flow = clock::now() - std::chrono::hours(1);
  auto last_stats = clock::now(), last_snapshot = clock::now();
  std::uint64_t inserted_mark = m.stats.inserted(), sampled_mark = m.stats.sampled();
  idl::TransitionBatch tb;
  idl::SampleRequest req;
  idl::PriorityUpdate pu;
  m.publish(0, inserted_mark, sampled_mark, false);
  auto publish_flow = [&] {
    idl::InsertFlow f;
    f.buffer(m.cfg.name);
    f.open(open);
    f.inserted(m.stats.inserted());
    f.stamp_ns(bus::monotonic_ns());
    (void)m.flow.write(f);
    last_flow = clock::now();
  };
  while (!stop_.load()) {
    ws.wait(std::chrono::milliseconds(20));
    while (m.requests.take(req)) m.on_request(req);
    while (m.priority_updates.take(pu)) m.on_priorities(pu);
    for (int i = 0; i < 64 && m.transitions.take(tb); ++i) queued.push_back(std::move(tb));
    for (int i = 0; !queued.empty() && m.limiter.can_insert(1); ++i) {
      m.ingest(queued.front());
      queued.pop_front();
      if (i % 8 == 7) m.serve();
    }
    m.serve();
    // What the log has synced is acknowledged; every worker's latest again with the flow (a
    // worker that started or missed one learns where it stands).
    for (const auto& w : m.log.advance()) m.publish_ack(w);
    if (auto s = m.log.error(); !s) return Error{"log: " + s.message()};
    const bool now_open = queued.empty() && m.limiter.can_insert(1);
    if (open && !now_open) m.stats.insert_blocked(m.stats.insert_blocked() + 1);
    if (now_open != open || seconds_since(last_flow) >= 0.5) {
      open = now_open;
      publish_flow();
      for (const auto& [w, st] : m.log.acknowledged().all()) m.publish_ack(w);
    }
    if (seconds_since(last_stats) >= m.cfg.stats_every_s) {
      m.publish(seconds_since(last_stats), inserted_mark, sampled_mark, false);
      inserted_mark = m.stats.inserted(), sampled_mark = m.stats.sampled();
      last_stats = clock::now();
    }
    if (!m.cfg.snapshot_path.empty() && (seconds_since(last_snapshot) >= m.cfg.snapshot_every_s ||
                                         m.log.log_bytes() >= static_cast<std::uint64_t>(m.cfg.log_max_mb) << 20)) {
      if (auto s = m.snapshot(); !s) return Error{"snapshot: " + s.message()};
      last_snapshot = clock::now();
    }
  }
  if (auto s = m.snapshot(); !s) return Error{"snapshot: " + s.message()};
  (void)m.log.advance();
  for (const auto& [w, st] : m.log.acknowledged().all()) m.publish_ack(w);
  m.publish(seconds_since(last_stats), inserted_mark, sampled_mark, true);
  BufferSummary sum;
  sum.size = m.store.size();
  sum.inserted = m.stats.inserted();
  sum.rejected_nonfinite = m.stats.rejected_nonfinite();
  sum.rejected_range = m.stats.rejected_range();
  sum.sampled = m.stats.sampled();
  sum.snapshots = m.stats.snapshots();
  sum.priorities_applied = m.stats.priorities_applied();
  sum.priorities_stale = m.stats.priorities_stale();
  sum.priority_updates_refused = m.stats.priority_updates_refused();
  return sum;
}

}  // namespace rdip::replay_buffer
