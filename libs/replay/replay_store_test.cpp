#include "replay/replay_store.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace rdip::replay {
namespace {

ReplayStore make(std::size_t cap) {
  auto s = ReplayStore::create({3, 1}, cap);
  EXPECT_TRUE(s.ok());
  return std::move(s).value();
}

// Transition i has obs (i, i, i), act -i, reward 0.5 i, next obs (i+1, ...), terminal when i % 5 == 0.
void add_numbered(ReplayStore& s, int i) {
  const float f = static_cast<float>(i);
  const float obs[3] = {f, f, f}, next[3] = {f + 1, f + 1, f + 1}, act = -f;
  ASSERT_TRUE(s.add(obs, &act, 0.5f * f, next, i % 5 == 0).ok());
}

TEST(ReplayStore, StoresAndGathersInOrder) {
  ReplayStore s = make(10);
  for (int i = 0; i < 4; ++i) add_numbered(s, i);
  EXPECT_EQ(s.size(), 4u);
  Batch b;
  const std::uint64_t pos[2] = {0, 3};
  s.gather(pos, 2, b);
  EXPECT_EQ(b.obs[0], 0.0f);
  EXPECT_EQ(b.obs[3], 3.0f);
  EXPECT_EQ(b.act[1], -3.0f);
  EXPECT_EQ(b.reward[1], 1.5f);
  EXPECT_EQ(b.next_obs[5], 4.0f);
  EXPECT_EQ(b.terminal[0], 1.0f);
  EXPECT_EQ(b.terminal[1], 0.0f);
}

TEST(ReplayStore, RingOverwritesTheOldest) {
  ReplayStore s = make(5);
  for (int i = 0; i < 12; ++i) add_numbered(s, i);
  EXPECT_EQ(s.size(), 5u);
  EXPECT_EQ(s.stats().added, 12u);
  Batch b;
  const std::uint64_t pos[5] = {0, 1, 2, 3, 4};
  s.gather(pos, 5, b);
  for (int j = 0; j < 5; ++j) EXPECT_EQ(b.obs[3 * j], static_cast<float>(7 + j));
}

TEST(ReplayStore, RejectsNonFiniteAndCountsIt) {
  ReplayStore s = make(5);
  const float good[3] = {1, 2, 3}, bad[3] = {1, NAN, 3}, act = 0.1f, inf_act = INFINITY;
  EXPECT_FALSE(s.add(bad, &act, 1.0f, good, false).ok());
  EXPECT_FALSE(s.add(good, &inf_act, 1.0f, good, false).ok());
  EXPECT_FALSE(s.add(good, &act, NAN, good, false).ok());
  EXPECT_FALSE(s.add(good, &act, 1.0f, bad, false).ok());
  EXPECT_EQ(s.size(), 0u);
  EXPECT_EQ(s.stats().rejected, 4u);
}

// Statistical: uniform sampling hits each of 10 stored transitions about equally (chi-square).
TEST(ReplayStore, SamplingIsUniform) {
  ReplayStore s = make(10);
  for (int i = 0; i < 10; ++i) add_numbered(s, i);
  Rng rng(9);
  Batch b;
  std::vector<int> hits(10, 0);
  for (int k = 0; k < 2000; ++k) {
    s.sample(rng, 32, b);
    for (int j = 0; j < 32; ++j) ++hits[static_cast<int>(b.obs[3 * j])];
  }
  const double expect = 2000 * 32 / 10.0;
  double chi2 = 0;
  for (int h : hits) chi2 += (h - expect) * (h - expect) / expect;
  EXPECT_LT(chi2, 27.9);  // p = 0.001, 9 dof
}

TEST(ReplayStore, MemoryIsTheRawFloatSize) {
  ReplayStore s = make(1000);
  EXPECT_EQ(s.bytes(), 1000u * (3 + 1 + 1 + 3 + 1) * sizeof(float));
}

TEST(ReplayStore, SnapshotRestoresContentsAndRingPosition) {
  ReplayStore s = make(5);
  for (int i = 0; i < 7; ++i) add_numbered(s, i);
  BinaryWriter w;
  s.save(w);
  ReplayStore back = make(5);
  BinaryReader r(w.bytes());
  ASSERT_TRUE(back.load(r).ok());
  add_numbered(s, 7);
  add_numbered(back, 7);
  Batch a, b;
  const std::uint64_t pos[5] = {0, 1, 2, 3, 4};
  s.gather(pos, 5, a);
  back.gather(pos, 5, b);
  EXPECT_EQ(a.obs, b.obs);
  EXPECT_EQ(a.terminal, b.terminal);
  EXPECT_EQ(back.stats().added, 8u);
  // Another capacity, or a truncated snapshot: refused, store unchanged.
  ReplayStore other = make(6);
  BinaryReader r2(w.bytes());
  EXPECT_FALSE(other.load(r2).ok());
  auto bytes = w.bytes();
  bytes.resize(bytes.size() - 3);
  BinaryReader r3(bytes);
  ReplayStore partial = make(5);
  add_numbered(partial, 42);
  EXPECT_FALSE(partial.load(r3).ok());
  EXPECT_EQ(partial.size(), 1u);
}

TEST(ReplayStore, CreateRejectsBadLayout) {
  EXPECT_FALSE(ReplayStore::create({0, 1}, 10).ok());
  EXPECT_FALSE(ReplayStore::create({3, 0}, 10).ok());
  EXPECT_FALSE(ReplayStore::create({3, 1}, 0).ok());
}

}  // namespace
}  // namespace rdip::replay
