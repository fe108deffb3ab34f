// A fixed-capacity ring store of transitions (s, a, r, s', terminal) with uniform sampling and,
// when created with PriorityOptions::enabled, proportional prioritized sampling (priority.h).
// Memory is exactly the raw float32 size of its contents plus a constant: one contiguous array
// per field, allocated once at construction; prioritized stores add a sum tree and a min tree of
// 2 x bit_ceil(capacity) doubles each (32 B per transition at a capacity of 2^20, 33.6 B at 1M).
// The oldest transition is overwritten when full. Sampling does not allocate once `out` has held
// the largest batch.
// Not thread-safe: the owner serialises add(), sample() and update_priorities() (the replay
// service runs them on one thread).
//
// Transition ids: the i-th transition ever accepted has id i. A stored transition keeps its id
// until it is overwritten (then the id is stale: first_id() > id), so a priority update for an id
// that has since been overwritten is skipped instead of hitting the newer transition in its slot.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/binary_io.h"
#include "core/result.h"
#include "core/rng.h"
#include "replay/priority.h"
#include "replay/sum_tree.h"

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
  // sample_prioritized() only: each transition's id and importance-sampling weight w_i.
  std::vector<std::uint64_t> ids;
  std::vector<float> weights;
};

struct StoreStats {
  std::uint64_t added = 0;     // accepted, all time
  std::uint64_t rejected = 0;  // refused by add(): non-finite values
};

class ReplayStore {
 public:
  // capacity >= 1, obs_size >= 1, act_size >= 1, valid priority options (else construction is
  // refused by create(), naming the problem).
  static Result<ReplayStore> create(Layout layout, std::size_t capacity, const PriorityOptions& priorities = {});

  // Stores one transition, or refuses it (counted) when any value is NaN or Inf: nothing
  // non-finite ever reaches the learner. Prioritized: it gets the largest priority seen so far.
  Status add(const float* obs, const float* act, float reward, const float* next_obs, bool terminal);

  // `n` transitions drawn uniformly with replacement. Requires size() >= 1.
  void sample(Rng& rng, int n, Batch& out) const;
  // Copies the transitions at the given positions (0 = oldest) into `out`.
  void gather(const std::uint64_t* positions, int n, Batch& out) const;

  // Prioritized replay (priority.h); errors when the store is not prioritized.
  bool prioritized() const { return priorities_.enabled; }
  const PriorityOptions& priority_options() const { return priorities_; }
  // `n` transitions drawn with probability P(i), stratified as in Schaul et al. (one draw from
  // each of n equal segments of the total priority), with their ids and weights w_i for this
  // beta. Requires size() >= 1 and beta in [0, 1].
  Status sample_prioritized(Rng& rng, int n, double beta, Batch& out) const;
  // Sets p_i = |td_errors[k]| + eps for the transition of ids[k]; ids no longer stored are
  // skipped. Returns how many were applied. A NaN or Inf error refuses the whole update (nothing
  // applied), naming the entry.
  Result<std::size_t> update_priorities(const std::uint64_t* ids, const float* td_errors, int n);
  // The same with the priorities p_i given directly (each finite and > 0).
  Result<std::size_t> set_priorities(const std::uint64_t* ids, const double* priorities, int n);
  // P(i) of a stored id (0 for one not stored or a uniform store).
  double probability(std::uint64_t id) const;
  // The priority new transitions get: the largest p_i set so far, 1 before any.
  double max_priority() const { return max_priority_; }
  // The id of the oldest stored transition; ids [first_id(), first_id() + size()) are stored.
  std::uint64_t first_id() const { return stats_.added - size_; }

  std::size_t size() const { return size_; }
  std::size_t capacity() const { return capacity_; }
  const Layout& layout() const { return layout_; }
  const StoreStats& stats() const { return stats_; }
  // Bytes held by the transition arrays.
  std::size_t bytes() const;

  // Snapshot: layout, capacity, ring position, counters, the stored transitions and (format 2)
  // the priorities. load() refuses a snapshot of another layout or capacity, or priorities made
  // with another alpha, leaving the store unchanged. `format` is the version the enclosing file
  // says it holds: 1 (before priorities) still loads; a prioritized store then gives every stored
  // transition priority 1, as new ones get, and a uniform store ignores saved priorities.
  static constexpr std::uint32_t kSnapshotFormat = 2;
  void save(BinaryWriter& w) const;
  Status load(BinaryReader& r, std::uint32_t format = kSnapshotFormat);

 private:
  ReplayStore(Layout layout, std::size_t capacity, const PriorityOptions& priorities);
  void copy_slot(std::size_t slot, int column, Batch& out) const;
  void resize_batch(int n, Batch& out) const;
  std::uint64_t id_of_slot(std::size_t slot) const;
  void save_priorities(BinaryWriter& w) const;
  Status load_priorities(BinaryReader& r, std::uint32_t format, std::size_t size, SumTree& tree, double& max_priority) const;

  Layout layout_;
  std::size_t capacity_ = 0;
  std::size_t size_ = 0;
  std::size_t next_ = 0;  // slot the next add() writes
  std::vector<float> obs_, act_, reward_, next_obs_, terminal_;
  StoreStats stats_;
  PriorityOptions priorities_;
  SumTree tree_;              // leaf = p_i^alpha per slot, 0 for empty slots; empty when uniform
  double max_priority_ = 1.0;
  double max_leaf_ = 1.0;     // max_priority_^alpha
};

}  // namespace rdip::replay
