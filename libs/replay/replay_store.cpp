#include "replay/replay_store.h"

#include <algorithm>
#include <cmath>

namespace rdip::replay {

Result<ReplayStore> ReplayStore::create(Layout layout, std::size_t capacity, const PriorityOptions& priorities) {
  if (layout.obs_size < 1) return Error{"replay store: obs_size must be >= 1"};
  if (layout.act_size < 1) return Error{"replay store: act_size must be >= 1"};
  if (capacity < 1) return Error{"replay store: capacity must be >= 1"};
  if (priorities.enabled)
    if (auto p = priorities.validate(); !p.empty()) return Error{"replay store: " + join_problems(p)};
  return ReplayStore(layout, capacity, priorities);
}

ReplayStore::ReplayStore(Layout layout, std::size_t capacity, const PriorityOptions& priorities)
    : layout_(layout),
      capacity_(capacity),
      obs_(capacity * layout.obs_size),
      act_(capacity * layout.act_size),
      reward_(capacity),
      next_obs_(capacity * layout.obs_size),
      terminal_(capacity),
      priorities_(priorities),
      tree_(priorities.enabled ? SumTree(capacity) : SumTree()) {}

std::size_t ReplayStore::bytes() const {
  return sizeof(float) * (obs_.size() + act_.size() + reward_.size() + next_obs_.size() + terminal_.size());
}

Status ReplayStore::add(const float* obs, const float* act, float reward, const float* next_obs,
                        bool terminal) {
  const int no = layout_.obs_size, na = layout_.act_size;
  auto finite = [](const float* p, int n) {
    return std::all_of(p, p + n, [](float v) { return std::isfinite(v); });
  };
  if (!finite(obs, no) || !finite(act, na) || !std::isfinite(reward) || !finite(next_obs, no)) {
    ++stats_.rejected;
    return Error{"transition rejected: non-finite value"};
  }
  const std::size_t s = next_;
  std::copy(obs, obs + no, obs_.data() + s * no);
  std::copy(act, act + na, act_.data() + s * na);
  reward_[s] = reward;
  std::copy(next_obs, next_obs + no, next_obs_.data() + s * no);
  terminal_[s] = terminal ? 1.0f : 0.0f;
  // Also resets the priority of the transition this one overwrites.
  if (prioritized()) tree_.set(s, max_leaf_);
  next_ = (next_ + 1) % capacity_;
  size_ = std::min(size_ + 1, capacity_);
  ++stats_.added;
  return Status::Ok();
}

void ReplayStore::copy_slot(std::size_t s, int j, Batch& out) const {
  const int no = layout_.obs_size, na = layout_.act_size;
  std::copy_n(obs_.data() + s * no, no, out.obs.data() + static_cast<std::size_t>(j) * no);
  std::copy_n(act_.data() + s * na, na, out.act.data() + static_cast<std::size_t>(j) * na);
  out.reward[j] = reward_[s];
  std::copy_n(next_obs_.data() + s * no, no, out.next_obs.data() + static_cast<std::size_t>(j) * no);
  out.terminal[j] = terminal_[s];
}

void ReplayStore::resize_batch(int n, Batch& out) const {
  const Layout& l = layout_;
  out.size = n;
  const std::size_t nn = static_cast<std::size_t>(n);
  // resize() keeps capacity: after the first call with the largest n nothing reallocates.
  out.obs.resize(nn * l.obs_size);
  out.act.resize(nn * l.act_size);
  out.reward.resize(nn);
  out.next_obs.resize(nn * l.obs_size);
  out.terminal.resize(nn);
}

void ReplayStore::sample(Rng& rng, int n, Batch& out) const {
  resize_batch(n, out);
  for (int j = 0; j < n; ++j) copy_slot(static_cast<std::size_t>(rng.below(size_)), j, out);
}

void ReplayStore::gather(const std::uint64_t* positions, int n, Batch& out) const {
  resize_batch(n, out);
  // Position 0 is the oldest transition: slot next_ when full, slot 0 before.
  const std::size_t oldest = size_ == capacity_ ? next_ : 0;
  for (int j = 0; j < n; ++j) copy_slot((oldest + positions[j]) % capacity_, j, out);
}

}  // namespace rdip::replay

namespace rdip::replay {

void ReplayStore::save(BinaryWriter& w) const {
  w.put<std::int32_t>(layout_.obs_size);
  w.put<std::int32_t>(layout_.act_size);
  w.put<std::uint64_t>(capacity_);
  w.put<std::uint64_t>(size_);
  w.put<std::uint64_t>(next_);
  w.put(stats_);
  // Slots [0, size) are the filled ones (the ring fills in order before it wraps).
  const std::size_t n = size_, no = static_cast<std::size_t>(layout_.obs_size),
                    na = static_cast<std::size_t>(layout_.act_size);
  w.put_array(obs_.data(), n * no);
  w.put_array(act_.data(), n * na);
  w.put_array(reward_.data(), n);
  w.put_array(next_obs_.data(), n * no);
  w.put_array(terminal_.data(), n);
  save_priorities(w);
}

Status ReplayStore::load(BinaryReader& r, std::uint32_t format) {
  std::int32_t obs_size = 0, act_size = 0;
  std::uint64_t capacity = 0, size = 0, next = 0;
  StoreStats stats;
  Status s = r.get(obs_size);
  if (s) s = r.get(act_size);
  if (s) s = r.get(capacity);
  if (s) s = r.get(size);
  if (s) s = r.get(next);
  if (s) s = r.get(stats);
  if (!s) return s;
  if (obs_size != layout_.obs_size || act_size != layout_.act_size || capacity != capacity_)
    return Error{r.source() + ": replay snapshot of layout obs " + std::to_string(obs_size) + ", act " +
                 std::to_string(act_size) + ", capacity " + std::to_string(capacity) +
                 " does not fit this store (obs " + std::to_string(layout_.obs_size) + ", act " +
                 std::to_string(layout_.act_size) + ", capacity " + std::to_string(capacity_) + ")"};
  // The ring writes transition `id` to slot id % capacity (transition ids, replay_store.h).
  if (size > capacity || next >= capacity || (size < capacity && next != size) || next != stats.added % capacity ||
      size > stats.added)
    return Error{r.source() + ": replay snapshot has an inconsistent ring position"};
  const std::size_t n = size, no = static_cast<std::size_t>(obs_size), na = static_cast<std::size_t>(act_size);
  // Into copies first, so that a truncated snapshot leaves the store unchanged.
  std::vector<float> obs(capacity * no), act(capacity * na), reward(capacity), next_obs(capacity * no), terminal(capacity);
  s = r.get_array(obs.data(), n * no);
  if (s) s = r.get_array(act.data(), n * na);
  if (s) s = r.get_array(reward.data(), n);
  if (s) s = r.get_array(next_obs.data(), n * no);
  if (s) s = r.get_array(terminal.data(), n);
  SumTree tree;
  double max_priority = 1.0;
  if (s) s = load_priorities(r, format, n, tree, max_priority);
  if (!s) return s;
  obs_.swap(obs), act_.swap(act), reward_.swap(reward), next_obs_.swap(next_obs), terminal_.swap(terminal);
  size_ = size, next_ = next, stats_ = stats;
  if (prioritized()) {
    tree_ = std::move(tree);
    max_priority_ = max_priority;
    max_leaf_ = std::pow(max_priority, priorities_.alpha);
  }
  return Status::Ok();
}

}  // namespace rdip::replay
