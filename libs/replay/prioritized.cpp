// ReplayStore's prioritized replay (Schaul et al. 2016, proportional variant; priority.h).
#include <algorithm>
#include <cmath>

#include "core/format.h"
#include "replay/replay_store.h"

namespace rdip::replay {

std::uint64_t ReplayStore::id_of_slot(std::size_t slot) const {
  // Stored ids are [first, added); id lives in slot id % capacity.
  const std::uint64_t first = first_id(), cap = capacity_;
  return first + (slot + cap - first % cap) % cap;
}

Status ReplayStore::sample_prioritized(Rng& rng, int n, double beta, Batch& out) const {
  if (!prioritized()) return Error{"replay store: prioritized sampling of a store created without priorities"};
  if (size_ == 0 || n < 1) return Error{"replay store: prioritized sampling needs n >= 1 and a stored transition"};
  if (!(beta >= 0 && beta <= 1)) return Error{"replay store: beta must be in [0, 1], got " + format_number(beta)};
  resize_batch(n, out);
  out.ids.resize(static_cast<std::size_t>(n));
  out.weights.resize(static_cast<std::size_t>(n));
  const double total = tree_.total(), segment = total / n;
  // w_i = (N P_i)^-beta / max_j (N P_j)^-beta = (leaf_i / min_j leaf_j)^-beta.
  const double min_leaf = tree_.min_positive();
  for (int j = 0; j < n; ++j) {
    const std::size_t slot = tree_.find((j + rng.uniform()) * segment);
    copy_slot(slot, j, out);
    out.ids[j] = id_of_slot(slot);
    out.weights[j] = static_cast<float>(std::pow(tree_.get(slot) / min_leaf, -beta));
  }
  return Status::Ok();
}

Result<std::size_t> ReplayStore::update_priorities(const std::uint64_t* ids, const float* td_errors, int n) {
  if (!prioritized()) return Error{"replay store: priority update of a store created without priorities"};
  for (int k = 0; k < n; ++k)
    if (!std::isfinite(td_errors[k]))
      return Error{"priority update: TD error " + std::to_string(k) + " is " + format_number(td_errors[k]) +
                   " (must be finite); nothing applied"};
  std::size_t applied = 0;
  const std::uint64_t first = first_id(), end = stats_.added;
  for (int k = 0; k < n; ++k) {
    if (ids[k] < first || ids[k] >= end) continue;  // overwritten since it was sampled
    const double p = std::abs(static_cast<double>(td_errors[k])) + priorities_.eps;
    max_priority_ = std::max(max_priority_, p);
    tree_.set(ids[k] % capacity_, std::pow(p, priorities_.alpha));
    ++applied;
  }
  max_leaf_ = std::pow(max_priority_, priorities_.alpha);
  return applied;
}

Result<std::size_t> ReplayStore::set_priorities(const std::uint64_t* ids, const double* priorities, int n) {
  if (!prioritized()) return Error{"replay store: priority update of a store created without priorities"};
  for (int k = 0; k < n; ++k) {
    const double leaf = std::pow(priorities[k], priorities_.alpha);
    if (!(priorities[k] > 0) || !std::isfinite(priorities[k]) || !(leaf > 0) || !std::isfinite(leaf))
      return Error{"priority update: priority " + std::to_string(k) + " is " + format_number(priorities[k]) +
                   " (must be finite and > 0); nothing applied"};
  }
  std::size_t applied = 0;
  const std::uint64_t first = first_id(), end = stats_.added;
  for (int k = 0; k < n; ++k) {
    if (ids[k] < first || ids[k] >= end) continue;
    max_priority_ = std::max(max_priority_, priorities[k]);
    tree_.set(ids[k] % capacity_, std::pow(priorities[k], priorities_.alpha));
    ++applied;
  }
  max_leaf_ = std::pow(max_priority_, priorities_.alpha);
  return applied;
}

double ReplayStore::probability(std::uint64_t id) const {
  if (!prioritized() || id < first_id() || id >= stats_.added) return 0.0;
  return tree_.get(id % capacity_) / tree_.total();
}

// Format 2: a flag, then (when prioritized) alpha, the largest priority and the leaves of slots
// [0, size) (the filled ones).
void ReplayStore::save_priorities(BinaryWriter& w) const {
  w.put<std::uint8_t>(prioritized() ? 1 : 0);
  if (!prioritized()) return;
  w.put(priorities_.alpha);
  w.put(max_priority_);
  std::vector<double> leaves(size_);
  for (std::size_t s = 0; s < size_; ++s) leaves[s] = tree_.get(s);
  w.put_vector(leaves);
}

Status ReplayStore::load_priorities(BinaryReader& r, std::uint32_t format, std::size_t size, SumTree& tree,
                                    double& max_priority) const {
  if (format != 1 && format != 2)
    return Error{r.source() + ": replay snapshot format " + std::to_string(format) + ", this build reads 1 and 2"};
  std::uint8_t saved = 0;
  double alpha = 0;
  std::vector<double> leaves;
  Status s;
  if (format >= 2) s = r.get(saved);
  if (s && saved > 1) return Error{r.source() + ": replay snapshot's priority flag is corrupt"};
  if (s && saved) s = r.get(alpha);
  if (s && saved) s = r.get(max_priority);
  if (s && saved) {
    leaves.resize(size);
    s = r.get_array(leaves.data(), size);
  }
  if (!s || !prioritized()) return s;  // a uniform store ignores saved priorities
  if (saved) {
    if (alpha != priorities_.alpha)
      return Error{r.source() + ": replay snapshot's priorities were made with per_alpha " + format_number(alpha) +
                   ", this store uses " + format_number(priorities_.alpha)};
    const bool valid = std::all_of(leaves.begin(), leaves.end(), [](double v) { return v > 0 && std::isfinite(v); });
    if (!valid || !(max_priority > 0 && std::isfinite(max_priority)))
      return Error{r.source() + ": replay snapshot's priorities are corrupt (not finite and > 0)"};
  } else {
    leaves.assign(size, 1.0);  // as new transitions before any update: p = 1, p^alpha = 1
    max_priority = 1.0;
  }
  tree = SumTree(capacity_);
  tree.assign(leaves.data(), size);
  return Status::Ok();
}

}  // namespace rdip::replay
