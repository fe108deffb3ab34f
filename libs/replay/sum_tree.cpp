#include "replay/sum_tree.h"

#include <algorithm>
#include <bit>
#include <cassert>
#include <cmath>
#include <limits>

namespace rdip::replay {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}

SumTree::SumTree(std::size_t leaves)
    : size_(leaves),
      base_(std::bit_ceil(std::max<std::size_t>(leaves, 1))),
      sum_(2 * base_, 0.0),
      min_(2 * base_, kInf) {}

void SumTree::pull(std::size_t node) {
  sum_[node] = sum_[2 * node] + sum_[2 * node + 1];
  min_[node] = std::min(min_[2 * node], min_[2 * node + 1]);
}

void SumTree::set(std::size_t i, double v) {
  assert(i < size_ && std::isfinite(v) && v >= 0);
  std::size_t node = base_ + i;
  sum_[node] = v;
  min_[node] = v > 0 ? v : kInf;
  for (node /= 2; node >= 1; node /= 2) pull(node);
}

void SumTree::assign(const double* leaves, std::size_t n) {
  assert(n <= size_);
  for (std::size_t i = 0; i < base_; ++i) {
    const double v = i < n ? leaves[i] : 0.0;
    sum_[base_ + i] = v;
    min_[base_ + i] = v > 0 ? v : kInf;
  }
  for (std::size_t node = base_ - 1; node >= 1; --node) pull(node);
}

double SumTree::min_positive() const { return min_.empty() ? kInf : min_[1]; }

std::size_t SumTree::find(double u) const {
  assert(total() > 0);
  std::size_t node = 1;
  // Invariant: sum_[node] > 0 (a sum of non-negative doubles is 0 only when every term is).
  while (node < base_) {
    const std::size_t left = 2 * node;
    if ((sum_[left] > 0 && u < sum_[left]) || !(sum_[left + 1] > 0)) {
      node = left;
    } else {
      u -= sum_[left];
      node = left + 1;
    }
  }
  return node - base_;
}

}  // namespace rdip::replay
