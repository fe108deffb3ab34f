// A fixed-capacity ring store of transitions (s, a, r, s', terminal) with uniform sampling.
// Memory is exactly the raw float32 size of its contents plus a constant: one contiguous array
// per field, allocated once at construction. The oldest transition is overwritten when full.
// Not thread-safe: the owner serialises add() and sample() (the replay service holds a lock).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/binary_io.h"
#include "core/result.h"
#include "core/rng.h"

namespace rdip::replay {

struct Layout {
  int obs_size = 0;
  int act_size = 0;
};

// A sampled minibatch, column-major features x batch (one contiguous column per transition),
// the layout libs/nn consumes. Buffers grow once to the largest batch asked for.
struct Batch {
  int size = 0;
  std::vector<float> obs, act, reward, next_obs, terminal;  // terminal: 1 where no bootstrap
};

struct StoreStats {
  std::uint64_t added = 0;     // accepted, all time
  std::uint64_t rejected = 0;  // refused by add(): non-finite values
};

class ReplayStore {
 public:
  // capacity >= 1, obs_size >= 1, act_size >= 1 (else construction is refused by create()).
  static Result<ReplayStore> create(Layout layout, std::size_t capacity);

  // Stores one transition, or refuses it (counted) when any value is NaN or Inf: nothing
  // non-finite ever reaches the learner.
  Status add(const float* obs, const float* act, float reward, const float* next_obs, bool terminal);

  // `n` transitions drawn uniformly with replacement. Requires size() >= 1.
  void sample(Rng& rng, int n, Batch& out) const;
  // Copies the transitions at the given positions (0 = oldest) into `out`.
  void gather(const std::uint64_t* positions, int n, Batch& out) const;

  std::size_t size() const { return size_; }
  std::size_t capacity() const { return capacity_; }
  const Layout& layout() const { return layout_; }
  const StoreStats& stats() const { return stats_; }
  // Bytes held by the transition arrays.
  std::size_t bytes() const;

  // Snapshot: layout, capacity, ring position, counters and the stored transitions. load()
  // refuses a snapshot of another layout or capacity, leaving the store unchanged.
  void save(BinaryWriter& w) const;
  Status load(BinaryReader& r);

 private:
  ReplayStore(Layout layout, std::size_t capacity);
  void copy_slot(std::size_t slot, int column, Batch& out) const;

  Layout layout_;
  std::size_t capacity_ = 0;
  std::size_t size_ = 0;
  std::size_t next_ = 0;  // slot the next add() writes
  std::vector<float> obs_, act_, reward_, next_obs_, terminal_;
  StoreStats stats_;
};

}  // namespace rdip::replay
