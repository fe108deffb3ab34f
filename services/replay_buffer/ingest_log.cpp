#include "ingest_log.h"

#include <cstring>
#include <set>

#include "fastdds/train.h"

namespace rdip::replay_buffer {

namespace {
// The payload's header: epoch, seq, count, obs_size, act_size, the name's length, then the name
// and the rows.
constexpr std::size_t kHead = 8 + 8 + 4 + 2 + 2 + 2;

template <class T>
void put(std::uint8_t*& p, T v) {
  std::memcpy(p, &v, sizeof v);
  p += sizeof v;
}
template <class T>
T get(const std::uint8_t*& p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  p += sizeof v;
  return v;
}
}  // namespace

Admit SourceTable::admit(const std::string& worker, std::uint64_t epoch, std::uint64_t seq) const {
  if (epoch == 0) return Admit::kStore;
  const SourceState* s = find(worker);
  if (!s || s->epoch != epoch) return seq == 0 ? Admit::kStore : Admit::kAhead;
  if (seq == s->batches) return Admit::kStore;
  return seq < s->batches ? Admit::kResent : Admit::kAhead;
}

void SourceTable::stored(const std::string& worker, std::uint64_t epoch, std::uint64_t seq, std::uint64_t transitions) {
  SourceState& s = sources_[worker];
  if (epoch != 0) s.epoch = epoch, s.batches = seq + 1;
  s.transitions += transitions;
}

const SourceState* SourceTable::find(const std::string& worker) const {
  const auto it = sources_.find(worker);
  return it == sources_.end() ? nullptr : &it->second;
}

void SourceTable::save(BinaryWriter& w) const {
  w.put<std::uint64_t>(sources_.size());
  for (const auto& [name, s] : sources_) {
    w.put_string(name);
    w.put(s.epoch), w.put(s.batches), w.put(s.transitions);
  }
}

Status SourceTable::load(BinaryReader& r) {
  std::uint64_t n = 0;
  if (auto s = r.get(n); !s) return s;
  if (n > (1u << 20)) return Error{r.source() + ": " + std::to_string(n) + " workers in the source table"};
  std::map<std::string, SourceState> sources;
  for (std::uint64_t i = 0; i < n; ++i) {
    std::string name;
    SourceState st;
    Status s = r.get_string(name, 64);
    if (s) s = r.get(st.epoch);
    if (s) s = r.get(st.batches);
    if (s) s = r.get(st.transitions);
    if (!s) return s;
    sources[name] = st;
  }
  sources_ = std::move(sources);
  return Status::Ok();
}

IngestLog::IngestLog(std::string base, int obs_size, int act_size)
    : base_(std::move(base)), obs_size_(obs_size), act_size_(act_size) {}

Admit IngestLog::admit(const idl::TransitionBatch& b) const {
  return stored_.admit(b.worker().to_string(), b.epoch(), b.seq());
}

void IngestLog::stored(const idl::TransitionBatch& b, const std::vector<std::uint8_t>& ok, std::uint64_t stored) {
  const std::string worker = b.worker().to_string();
  stored_.stored(worker, b.epoch(), b.seq(), stored);
  const SourceState state = *stored_.find(worker);
  if (!log_) {
    due_.push_back({0, worker, state, stored});
    return;
  }
  const int O = obs_size_, A = act_size_;
  const std::size_t row = static_cast<std::size_t>(2 * O + A + 2);
  const std::size_t bytes = kHead + worker.size() + stored * row * sizeof(float);
  const std::uint64_t ticket = log_->append(bytes, [&](std::uint8_t* p) {
    put(p, b.epoch()), put(p, b.seq()), put(p, static_cast<std::uint32_t>(stored));
    put(p, static_cast<std::uint16_t>(O)), put(p, static_cast<std::uint16_t>(A));
    put(p, static_cast<std::uint16_t>(worker.size()));
    std::memcpy(p, worker.data(), worker.size());
    p += worker.size();
    for (std::size_t i = 0; i < ok.size(); ++i) {
      if (!ok[i]) continue;
      const auto copy = [&](const float* src, std::size_t n) {
        std::memcpy(p, src, n * sizeof(float));
        p += n * sizeof(float);
      };
      copy(b.obs().data() + i * O, O);
      copy(b.act().data() + i * A, A);
      copy(b.reward().data() + i, 1);
      copy(b.next_obs().data() + i * O, O);
      const float terminal = b.terminal()[i] != 0 ? 1.0f : 0.0f;
      copy(&terminal, 1);
    }
  });
  due_.push_back({ticket, worker, state, stored});
}

std::vector<std::string> IngestLog::advance() {
  const std::uint64_t durable = log_ ? log_->durable() : 0;
  std::set<std::string> changed;
  while (!due_.empty() && (!log_ || due_.front().ticket <= durable)) {
    const Due& d = due_.front();
    acked_.set(d.worker, d.state);
    acked_transitions_ += d.transitions;
    changed.insert(d.worker);
    due_.pop_front();
  }
  return {changed.begin(), changed.end()};
}

Result<std::uint64_t> IngestLog::begin_snapshot() {
  if (!log_) return std::uint64_t{0};
  return log_->rotate();
}

void IngestLog::end_snapshot(std::uint64_t first_segment) {
  if (log_) log_->remove_before(first_segment);
}

Status IngestLog::load_sources(BinaryReader& r) {
  if (auto s = stored_.load(r); !s) return s;
  acked_ = stored_;
  return Status::Ok();
}

Result<RestoreSummary> IngestLog::restore(std::uint64_t first_segment, std::uint64_t inserted,
                                          const std::function<std::uint64_t(const LoggedBatch&)>& store) {
  RestoreSummary sum;
  acked_transitions_ = inserted;
  if (base_.empty()) return sum;
  std::vector<float> rows;
  const auto segments = replay::list_segments(base_);
  std::uint64_t next = first_segment;
  for (std::uint64_t seg : segments) {
    if (seg < first_segment) continue;
    next = seg + 1;
    auto read = replay::read_segment(replay::segment_path(base_, seg), [&](const std::uint8_t* p, std::size_t n) -> Status {
      if (n < kHead) return Error{"shorter than its header"};
      const std::uint8_t* end = p + n;
      LoggedBatch b;
      b.epoch = get<std::uint64_t>(p), b.seq = get<std::uint64_t>(p), b.count = get<std::uint32_t>(p);
      b.obs_size = get<std::uint16_t>(p), b.act_size = get<std::uint16_t>(p);
      const std::size_t name = get<std::uint16_t>(p);
      if (b.obs_size != obs_size_ || b.act_size != act_size_)
        return Error{"logged by a buffer of obs_size " + std::to_string(b.obs_size) + " and act_size " +
                     std::to_string(b.act_size) + ", this one has " + std::to_string(obs_size_) + " and " +
                     std::to_string(act_size_)};
      const std::size_t floats = static_cast<std::size_t>(b.count) * (2 * obs_size_ + act_size_ + 2);
      if (static_cast<std::size_t>(end - p) != name + floats * sizeof(float)) return Error{"its size does not match its count"};
      b.worker.assign(reinterpret_cast<const char*>(p), name);
      rows.resize(floats);  // aligned for the store
      std::memcpy(rows.data(), p + name, floats * sizeof(float));
      b.rows = rows.data();
      const std::uint64_t added = store(b);
      stored_.stored(b.worker, b.epoch, b.seq, added);
      acked_.stored(b.worker, b.epoch, b.seq, added);
      acked_transitions_ += added;
      sum.transitions += added;
      ++sum.batches;
      return Status::Ok();
    });
    if (!read) return Error{read.message()};
    ++sum.segments;
    sum.torn_bytes += read->torn_bytes;
  }
  auto log = replay::SegmentLog::open(base_, next);
  if (!log) return Error{log.message()};
  log_ = std::move(*log);
  log_->remove_before(first_segment);
  return sum;
}

}  // namespace rdip::replay_buffer
