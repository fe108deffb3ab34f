#include "replay/replay_store.h"

#include <algorithm>
#include <cmath>

namespace rdip::replay {

Result<ReplayStore> ReplayStore::create(Layout layout, std::size_t capacity) {
  if (layout.obs_size < 1) return Error{"replay store: obs_size must be >= 1"};
  if (layout.act_size < 1) return Error{"replay store: act_size must be >= 1"};
  if (capacity < 1) return Error{"replay store: capacity must be >= 1"};
  return ReplayStore(layout, capacity);
}

ReplayStore::ReplayStore(Layout layout, std::size_t capacity)
    : layout_(layout),
      capacity_(capacity),
      obs_(capacity * layout.obs_size),
      act_(capacity * layout.act_size),
      reward_(capacity),
      next_obs_(capacity * layout.obs_size),
      terminal_(capacity) {}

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

static void size_batch(const Layout& l, int n, Batch& out) {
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
  size_batch(layout_, n, out);
  for (int j = 0; j < n; ++j) copy_slot(static_cast<std::size_t>(rng.below(size_)), j, out);
}

void ReplayStore::gather(const std::uint64_t* positions, int n, Batch& out) const {
  size_batch(layout_, n, out);
  // Position 0 is the oldest transition: slot next_ when full, slot 0 before.
  const std::size_t oldest = size_ == capacity_ ? next_ : 0;
  for (int j = 0; j < n; ++j) copy_slot((oldest + positions[j]) % capacity_, j, out);
}

}  // namespace rdip::replay
