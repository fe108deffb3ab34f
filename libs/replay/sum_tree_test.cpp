#include "replay/sum_tree.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "core/rng.h"

namespace rdip::replay {
namespace {

// Brute force: the leaf whose prefix interval holds u.
std::size_t linear_find(const std::vector<double>& v, double u) {
  double prefix = 0;
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (v[i] > 0 && u < prefix + v[i]) return i;
    prefix += v[i];
  }
  return v.size();
}

TEST(SumTree, TotalMinAndFindMatchBruteForce) {
  Rng rng(3);
  for (std::size_t n : {1u, 2u, 3u, 7u, 8u, 9u, 1000u}) {
    SumTree t(n);
    std::vector<double> v(n, 0.0);
    for (int k = 0; k < 3000; ++k) {
      const std::size_t i = rng.below(n);
      v[i] = rng.uniform() < 0.2 ? 0.0 : rng.uniform(0.0, 5.0);  // zeros: empty slots
      t.set(i, v[i]);
    }
    double total = 0, min = std::numeric_limits<double>::infinity();
    for (double x : v) total += x, min = x > 0 ? std::min(min, x) : min;
    ASSERT_NEAR(t.total(), total, 1e-9 * total) << n;
    EXPECT_EQ(t.min_positive(), min) << n;
    if (!(total > 0)) continue;
    for (int k = 0; k < 200; ++k) {
      // Away from interval edges, where the tree's and the loop's rounding may differ.
      const double u = rng.uniform() * t.total();
      const std::size_t i = t.find(u), j = linear_find(v, u);
      if (i != j) {
        double prefix = 0;
        for (std::size_t m = 0; m < std::min(i, j); ++m) prefix += v[m];
        EXPECT_NEAR(u, prefix + v[std::min(i, j)], 1e-9 * total) << "n " << n << " u " << u;
      }
      EXPECT_GT(v[i], 0.0);
    }
  }
}

TEST(SumTree, FindNeverReturnsAnEmptyLeafEvenOutsideTheRange) {
  SumTree t(6);
  t.set(1, 2.0);
  t.set(4, 3.0);  // leaves 0, 2, 3, 5 empty
  for (double u : {-1.0, 0.0, 1.999, 2.0, 4.999, 5.0, 5.0000001, 100.0}) {
    const std::size_t i = t.find(u);
    EXPECT_TRUE(i == 1 || i == 4) << u;
  }
  EXPECT_EQ(t.find(-1.0), 1u);
  EXPECT_EQ(t.find(1.5), 1u);
  EXPECT_EQ(t.find(2.5), 4u);
  EXPECT_EQ(t.find(100.0), 4u);
  EXPECT_EQ(t.min_positive(), 2.0);
  t.set(1, 0.0);
  EXPECT_EQ(t.min_positive(), 3.0);
  EXPECT_EQ(t.find(0.0), 4u);
}

// The tree is a function of its leaves: assign() equals any sequence of set() bit for bit.
TEST(SumTree, RebuildFromLeavesIsBitIdentical) {
  Rng rng(5);
  const std::size_t n = 777;
  SumTree incremental(n);
  for (int k = 0; k < 20000; ++k) incremental.set(rng.below(n), rng.uniform(0.0, 1e3) * rng.uniform());
  std::vector<double> leaves(n);
  for (std::size_t i = 0; i < n; ++i) leaves[i] = incremental.get(i);
  SumTree rebuilt(n);
  rebuilt.assign(leaves.data(), n);
  EXPECT_EQ(rebuilt.total(), incremental.total());
  EXPECT_EQ(rebuilt.min_positive(), incremental.min_positive());
  for (int k = 0; k < 1000; ++k) {
    const double u = rng.uniform() * incremental.total();
    ASSERT_EQ(rebuilt.find(u), incremental.find(u));
  }
}

TEST(SumTree, EmptyTreeHasNoMass) {
  SumTree t(4);
  EXPECT_EQ(t.total(), 0.0);
  EXPECT_TRUE(std::isinf(t.min_positive()));
  EXPECT_EQ(SumTree().total(), 0.0);
}

}  // namespace
}  // namespace rdip::replay
