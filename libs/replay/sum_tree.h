// A sum tree with a min tree beside it, over a fixed number of non-negative leaves (the priorities
// of prioritized replay): set a leaf, the total, the smallest positive leaf, and the leaf at a
// prefix sum, each in O(log n). Every internal node is the exact sum (and min) of its two
// children, recomputed on every change, so the tree is a function of its leaves alone: rebuilding
// it from saved leaves gives it back bit for bit, with no drift from incremental updates.
// Memory: two arrays of 2 * bit_ceil(n) doubles, allocated at construction.
// Not thread-safe.
#pragma once

#include <cstddef>
#include <vector>

namespace rdip::replay {

class SumTree {
 public:
  SumTree() = default;                  // no leaves
  explicit SumTree(std::size_t leaves);  // all 0

  std::size_t size() const { return size_; }
  // v must be finite and >= 0 (the caller validates; checked by assert).
  void set(std::size_t i, double v);
  double get(std::size_t i) const { return sum_[base_ + i]; }
  // Sets every leaf from `leaves` (n <= size(); the rest become 0) in O(size()).
  void assign(const double* leaves, std::size_t n);

  double total() const { return sum_.empty() ? 0.0 : sum_[1]; }
  // The smallest leaf > 0; +inf when every leaf is 0 (a 0 leaf is an empty slot).
  double min_positive() const;
  // The leaf i with prefix(i) <= u < prefix(i) + leaf(i), prefix(i) the sum of leaves before i.
  // Requires total() > 0. Always returns a leaf > 0, also for u outside [0, total()) from rounding
  // (u < 0 gives the first positive leaf, u >= total() the last).
  std::size_t find(double u) const;

 private:
  void pull(std::size_t node);
  std::size_t size_ = 0, base_ = 1;  // base_: leaves start at sum_[base_], a power of two >= size_
  std::vector<double> sum_, min_;
};

}  // namespace rdip::replay
