// Prioritized replay in the store: P(i), the importance weights, max priority for new
// transitions, stale ids, rejections and snapshots (Schaul et al. 2016, proportional variant).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "replay/replay_store.h"

namespace rdip::replay {
namespace {

PriorityOptions per(double alpha = 0.6) {
  PriorityOptions o;
  o.enabled = true;
  o.alpha = alpha;
  return o;
}

ReplayStore make(std::size_t cap, const PriorityOptions& o = per()) {
  auto s = ReplayStore::create({3, 1}, cap, o);
  EXPECT_TRUE(s.ok()) << (s.ok() ? "" : s.message());
  return std::move(s).value();
}

// Transition i has obs (i, i, i): a sampled column tells which transition it is.
void add_numbered(ReplayStore& s, int i) {
  const float f = static_cast<float>(i);
  const float obs[3] = {f, f, f}, next[3] = {f + 1, f + 1, f + 1}, act = 0.5f;
  ASSERT_TRUE(s.add(obs, &act, 0.5f * f, next, false).ok());
}

std::vector<std::uint64_t> iota_ids(std::uint64_t first, int n) {
  std::vector<std::uint64_t> ids(n);
  for (int k = 0; k < n; ++k) ids[k] = first + k;
  return ids;
}

TEST(Prioritized, NewTransitionsGetTheLargestPrioritySoFar) {
  ReplayStore s = make(10);
  for (int i = 0; i < 3; ++i) add_numbered(s, i);
  EXPECT_EQ(s.max_priority(), 1.0);
  for (std::uint64_t id = 0; id < 3; ++id) EXPECT_DOUBLE_EQ(s.probability(id), 1.0 / 3);
  const std::uint64_t id0 = 0;
  const float td = -3.0f;  // |TD error| counts
  auto applied = s.update_priorities(&id0, &td, 1);
  ASSERT_TRUE(applied.ok()) << applied.message();
  EXPECT_EQ(*applied, 1u);
  const double p0 = 3.0 + 1e-6;
  EXPECT_DOUBLE_EQ(s.max_priority(), p0);
  add_numbered(s, 3);
  const double a = 0.6, total = 2 * std::pow(p0, a) + 2.0;
  EXPECT_DOUBLE_EQ(s.probability(0), std::pow(p0, a) / total);
  EXPECT_DOUBLE_EQ(s.probability(1), 1.0 / total);
  EXPECT_DOUBLE_EQ(s.probability(3), std::pow(p0, a) / total);  // the new one: at max priority
  EXPECT_EQ(s.probability(4), 0.0);                              // not stored
}

// Statistical: over many stratified batches each transition is drawn in proportion to
// p_i^alpha (chi-square, 9 degrees of freedom), and every sampled column is that transition.
TEST(Prioritized, SamplingFrequenciesMatchThePriorities) {
  ReplayStore s = make(10);
  for (int i = 0; i < 10; ++i) add_numbered(s, i);
  std::vector<double> p(10);
  for (int i = 0; i < 10; ++i) p[i] = 0.5 * (i + 1);
  const auto ids = iota_ids(0, 10);
  ASSERT_TRUE(s.set_priorities(ids.data(), p.data(), 10).ok());
  Rng rng(9);
  Batch b;
  std::vector<int> hits(10, 0);
  const int batches = 2000, n = 32;
  for (int k = 0; k < batches; ++k) {
    ASSERT_TRUE(s.sample_prioritized(rng, n, 0.4, b).ok());
    for (int j = 0; j < n; ++j) {
      ASSERT_EQ(b.obs[3 * j], static_cast<float>(b.ids[j]));
      ++hits[b.ids[j]];
    }
  }
  double chi2 = 0, norm = 0;
  for (double x : p) norm += std::pow(x, 0.6);
  for (int i = 0; i < 10; ++i) {
    const double expect = batches * n * std::pow(p[i], 0.6) / norm;
    EXPECT_NEAR(s.probability(i), std::pow(p[i], 0.6) / norm, 1e-12);
    chi2 += (hits[i] - expect) * (hits[i] - expect) / expect;
  }
  EXPECT_LT(chi2, 27.9);  // p = 0.001
  // And the test can fail: against uniform frequencies the same counts are far off.
  double chi2_uniform = 0;
  for (int h : hits) chi2_uniform += (h - batches * n / 10.0) * (h - batches * n / 10.0) / (batches * n / 10.0);
  EXPECT_GT(chi2_uniform, 1000.0);
}

// w_i = (N P(i))^-beta / max_j (N P(j))^-beta, j over every stored transition.
TEST(Prioritized, WeightsFollowTheFormula) {
  ReplayStore s = make(16);
  for (int i = 0; i < 12; ++i) add_numbered(s, i);
  std::vector<double> p(12);
  for (int i = 0; i < 12; ++i) p[i] = 0.1 + i * i;
  const auto ids = iota_ids(0, 12);
  ASSERT_TRUE(s.set_priorities(ids.data(), p.data(), 12).ok());
  Rng rng(2);
  Batch b;
  for (double beta : {0.0, 0.4, 1.0}) {
    double max_w = 0;
    for (std::uint64_t id = 0; id < 12; ++id) max_w = std::max(max_w, std::pow(12 * s.probability(id), -beta));
    for (int k = 0; k < 20; ++k) {
      ASSERT_TRUE(s.sample_prioritized(rng, 8, beta, b).ok());
      for (int j = 0; j < 8; ++j) {
        const double w = std::pow(12 * s.probability(b.ids[j]), -beta) / max_w;
        EXPECT_NEAR(b.weights[j], w, 1e-6 * w) << "beta " << beta;
        EXPECT_LE(b.weights[j], 1.0f);
      }
    }
  }
  EXPECT_FALSE(s.sample_prioritized(rng, 8, 1.5, b).ok());
  EXPECT_FALSE(s.sample_prioritized(rng, 8, NAN, b).ok());
}

TEST(Prioritized, BetaAnnealsLinearlyToOne) {
  PriorityOptions o = per();
  EXPECT_DOUBLE_EQ(o.beta(0), 0.4);
  EXPECT_DOUBLE_EQ(o.beta(500'000), 0.7);
  EXPECT_DOUBLE_EQ(o.beta(1'000'000), 1.0);
  EXPECT_DOUBLE_EQ(o.beta(5'000'000), 1.0);
}

// A priority update for a transition overwritten since it was sampled is skipped: it must not
// land on the newer transition in the same slot, which keeps the max priority it got.
TEST(Prioritized, StaleIdsAreSkippedAndOverwrittenSlotsReset) {
  ReplayStore s = make(5);
  for (int i = 0; i < 5; ++i) add_numbered(s, i);
  std::vector<double> small(5, 0.01);
  auto ids = iota_ids(0, 5);
  ASSERT_TRUE(s.set_priorities(ids.data(), small.data(), 5).ok());
  for (int i = 5; i < 8; ++i) add_numbered(s, i);  // overwrites ids 0, 1, 2
  EXPECT_EQ(s.first_id(), 3u);
  const std::vector<float> td(5, 0.0f);
  auto applied = s.update_priorities(ids.data(), td.data(), 5);
  ASSERT_TRUE(applied.ok());
  EXPECT_EQ(*applied, 2u);  // ids 3 and 4
  const double leaf_new = 1.0, leaf_td0 = std::pow(1e-6, 0.6), total = 3 * leaf_new + 2 * leaf_td0;
  for (std::uint64_t id : {5u, 6u, 7u}) EXPECT_DOUBLE_EQ(s.probability(id), leaf_new / total) << id;
  for (std::uint64_t id : {3u, 4u}) EXPECT_DOUBLE_EQ(s.probability(id), leaf_td0 / total) << id;
  EXPECT_EQ(s.probability(0), 0.0);
  const std::uint64_t future = 8;
  EXPECT_EQ(*s.update_priorities(&future, td.data(), 1), 0u);  // not inserted yet: skipped too
}

TEST(Prioritized, NonFiniteOrZeroPrioritiesAreRefusedWhole) {
  ReplayStore s = make(5);
  for (int i = 0; i < 3; ++i) add_numbered(s, i);
  const auto ids = iota_ids(0, 3);
  const float nan_td[3] = {1.0f, NAN, 2.0f}, inf_td[3] = {1.0f, 2.0f, INFINITY};
  auto r = s.update_priorities(ids.data(), nan_td, 3);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("TD error 1 is nan"), std::string::npos) << r.message();
  EXPECT_FALSE(s.update_priorities(ids.data(), inf_td, 3).ok());
  const double zero[3] = {1.0, 0.0, 2.0}, negative[3] = {-1.0, 1.0, 1.0};
  r = s.set_priorities(ids.data(), zero, 3);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("priority 1 is 0 (must be finite and > 0)"), std::string::npos) << r.message();
  EXPECT_FALSE(s.set_priorities(ids.data(), negative, 3).ok());
  for (std::uint64_t id = 0; id < 3; ++id) EXPECT_DOUBLE_EQ(s.probability(id), 1.0 / 3);  // nothing applied
  EXPECT_EQ(s.max_priority(), 1.0);
}

TEST(Prioritized, OptionsAreValidatedAndAUniformStoreRefusesPrioritizedCalls) {
  PriorityOptions bad = per(2.0);
  bad.eps = 0;
  bad.beta0 = -1;
  bad.beta_updates = 0;
  auto c = ReplayStore::create({3, 1}, 10, bad);
  ASSERT_FALSE(c.ok());
  for (const char* f : {"per_alpha", "per_eps", "per_beta ", "per_beta_updates"})
    EXPECT_NE(c.message().find(f), std::string::npos) << c.message();
  bad.enabled = false;  // ignored when off
  EXPECT_TRUE(ReplayStore::create({3, 1}, 10, bad).ok());

  ReplayStore u = make(5, PriorityOptions{});
  add_numbered(u, 0);
  Rng rng(1);
  Batch b;
  EXPECT_FALSE(u.sample_prioritized(rng, 4, 0.4, b).ok());
  const std::uint64_t id = 0;
  const float td = 1;
  EXPECT_FALSE(u.update_priorities(&id, &td, 1).ok());
  EXPECT_EQ(u.probability(0), 0.0);
  ReplayStore empty = make(5);
  EXPECT_FALSE(empty.sample_prioritized(rng, 4, 0.4, b).ok());
}

TEST(Prioritized, AlphaZeroIsUniform) {
  ReplayStore s = make(4, per(0.0));
  for (int i = 0; i < 4; ++i) add_numbered(s, i);
  const double p[4] = {1, 10, 100, 1000};
  const auto ids = iota_ids(0, 4);
  ASSERT_TRUE(s.set_priorities(ids.data(), p, 4).ok());
  for (std::uint64_t id = 0; id < 4; ++id) EXPECT_DOUBLE_EQ(s.probability(id), 0.25);
}

std::vector<std::uint8_t> snapshot(const ReplayStore& s) {
  BinaryWriter w;
  s.save(w);
  return w.bytes();
}

TEST(Prioritized, SnapshotCarriesThePrioritiesExactly) {
  ReplayStore s = make(6);
  for (int i = 0; i < 9; ++i) add_numbered(s, i);
  Rng rng(4);
  Batch b;
  ASSERT_TRUE(s.sample_prioritized(rng, 4, 0.4, b).ok());
  const std::vector<float> td = {0.5f, 2.0f, 0.1f, 7.0f};
  ASSERT_TRUE(s.update_priorities(b.ids.data(), td.data(), 4).ok());
  const auto bytes = snapshot(s);
  ReplayStore back = make(6);
  BinaryReader r(bytes);
  const Status st = back.load(r);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(back.max_priority(), s.max_priority());
  for (std::uint64_t id = 0; id < 9; ++id) EXPECT_EQ(back.probability(id), s.probability(id)) << id;
  add_numbered(s, 9);
  add_numbered(back, 9);
  Rng r1(7), r2(7);
  Batch b1, b2;
  ASSERT_TRUE(s.sample_prioritized(r1, 16, 0.5, b1).ok());
  ASSERT_TRUE(back.sample_prioritized(r2, 16, 0.5, b2).ok());
  EXPECT_EQ(b1.ids, b2.ids);
  EXPECT_EQ(b1.weights, b2.weights);
  EXPECT_EQ(b1.obs, b2.obs);

  // Priorities of another alpha are refused, naming it; a truncated snapshot changes nothing.
  ReplayStore other_alpha = make(6, per(0.5));
  BinaryReader r3(bytes);
  const Status mismatch = other_alpha.load(r3);
  ASSERT_FALSE(mismatch.ok());
  EXPECT_NE(mismatch.message().find("per_alpha"), std::string::npos) << mismatch.message();
  auto cut = bytes;
  cut.resize(cut.size() - 5);
  ReplayStore partial = make(6);
  add_numbered(partial, 42);
  BinaryReader r4(cut);
  EXPECT_FALSE(partial.load(r4).ok());
  EXPECT_EQ(partial.size(), 1u);
  EXPECT_DOUBLE_EQ(partial.probability(0), 1.0);
  // A uniform store reads a prioritized snapshot and ignores the priorities.
  ReplayStore uniform = make(6, PriorityOptions{});
  BinaryReader r5(bytes);
  ASSERT_TRUE(uniform.load(r5).ok());
  EXPECT_EQ(uniform.size(), 6u);
}

// Format 1 (before priorities) is format 2 of a uniform store without its flag byte: it still
// loads, and a prioritized store gives every stored transition priority 1.
TEST(Prioritized, FormatOneSnapshotsStillLoad) {
  ReplayStore u = make(6, PriorityOptions{});
  for (int i = 0; i < 8; ++i) add_numbered(u, i);
  auto v1 = snapshot(u);
  ASSERT_EQ(v1.back(), 0u);
  v1.pop_back();
  ReplayStore s = make(6);
  BinaryReader r(v1);
  const Status st = s.load(r, 1);
  ASSERT_TRUE(st.ok()) << st.message();
  EXPECT_EQ(s.size(), 6u);
  EXPECT_EQ(s.first_id(), 2u);
  for (std::uint64_t id = 2; id < 8; ++id) EXPECT_DOUBLE_EQ(s.probability(id), 1.0 / 6);
  EXPECT_EQ(s.max_priority(), 1.0);
  ReplayStore u2 = make(6, PriorityOptions{});
  BinaryReader r2(v1);
  EXPECT_TRUE(u2.load(r2, 1).ok());
  BinaryReader r3(v1);
  const Status future = u2.load(r3, 3);
  ASSERT_FALSE(future.ok());
  EXPECT_NE(future.message().find("format 3"), std::string::npos) << future.message();
}

}  // namespace
}  // namespace rdip::replay
