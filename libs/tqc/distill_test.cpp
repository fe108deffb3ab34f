#include "tqc/distill.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/rng.h"
#include "tqc/agent.h"
#include "tqc/export.h"

namespace rdip::tqc {
namespace {

using policy::Policy;

Policy random_policy(std::uint64_t seed, std::vector<int> hidden = {32, 32}) {
  TqcOptions o;
  o.obs_size = 5;
  o.actor_hidden = std::move(hidden);
  o.critic_hidden = {8};
  o.batch_size = 4;
  o.seed = seed;
  return export_policy(std::move(Agent::create(o)).value(), {});
}

std::vector<float> random_obs(std::size_t n, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<float> x(n * 5);
  for (float& v : x) v = static_cast<float>(rng.uniform(-2, 2));
  return x;
}

double mse(Policy& a, Policy& b, const std::vector<float>& obs) {
  const int n = static_cast<int>(obs.size() / 5);
  std::vector<float> ya(n), yb(n);
  a.act(obs.data(), n, ya.data());
  b.act(obs.data(), n, yb.data());
  double s = 0;
  for (int i = 0; i < n; ++i) s += (ya[i] - yb[i]) * (ya[i] - yb[i]);
  return s / n;
}

TEST(Distill, FitsATeachersActionsOnUnseenStates) {
  Policy teacher = random_policy(1), student = random_policy(2);
  // A teacher whose actions span the range (the random net's are small).
  teacher.mlp().params() *= 3.0f;
  const std::size_t n = 20000;
  const std::vector<float> obs = random_obs(n, 3), fresh = random_obs(2000, 4);
  std::vector<float> labels(n);
  teacher.act(obs.data(), static_cast<int>(n), labels.data());
  const double before = mse(student, teacher, fresh);
  DistillOptions o;
  o.epochs = 30;
  o.lr = 1e-3;
  o.holdout_block = 100;
  auto r = distill(student, obs.data(), labels.data(), n, o);
  ASSERT_TRUE(r.ok()) << r.message();
  EXPECT_EQ(r->held_out, 2000u);
  EXPECT_EQ(r->train, 18000u);
  ASSERT_EQ(r->epochs.size(), 31u);
  const double after = mse(student, teacher, fresh);
  EXPECT_GT(before, 0.05);
  EXPECT_LT(after, 0.02 * before) << "before " << before << ", after " << after;
  EXPECT_LT(r->epochs[r->best_epoch].holdout_mse, 0.02 * r->epochs[0].holdout_mse);
}

TEST(Distill, KeepsTheBestEpochsWeights) {
  // Labels that are noise: the held-out error cannot keep falling, the fit overfits.
  Policy start = random_policy(5, {64});
  const std::size_t n = 400;
  const std::vector<float> obs = random_obs(n, 6);
  std::vector<float> labels(n);
  Rng rng(7);
  for (float& l : labels) l = static_cast<float>(rng.uniform(-0.9, 0.9));
  DistillOptions o;
  o.epochs = 40;
  o.batch_size = 50;
  o.lr = 3e-3;
  o.holdout = 0.5;
  o.holdout_block = 1;
  Policy a = start;
  auto r = distill(a, obs.data(), labels.data(), n, o);
  ASSERT_TRUE(r.ok()) << r.message();
  double best = r->epochs[0].holdout_mse;
  for (const DistillEpoch& e : r->epochs) best = std::min(best, e.holdout_mse);
  EXPECT_EQ(r->epochs[r->best_epoch].holdout_mse, best);
  EXPECT_LT(r->best_epoch, o.epochs) << "the noise was fitted to the end: no overfitting to test";
  // The same fit stopped at the best epoch gives the very weights the policy has now.
  Policy b = start;
  if (r->best_epoch > 0) {
    o.epochs = r->best_epoch;
    ASSERT_TRUE(distill(b, obs.data(), labels.data(), n, o).ok());
  }
  EXPECT_EQ(a.mlp().params(), b.mlp().params());
  // Asked for the last epoch, the fit keeps the overfitted weights, not the best ones.
  Policy c = start;
  o.epochs = 40, o.keep_best = false;
  auto last = distill(c, obs.data(), labels.data(), n, o);
  ASSERT_TRUE(last.ok()) << last.message();
  EXPECT_EQ(last->best_epoch, r->best_epoch);
  EXPECT_NE(c.mlp().params(), a.mlp().params());
  o.epochs = 41;
  Policy d = start;
  ASSERT_TRUE(distill(d, obs.data(), labels.data(), n, o).ok());
  EXPECT_NE(c.mlp().params(), d.mlp().params());  // the 41st epoch moved them on
}

// A teacher with a sign-flip symmetry (odd under negating coordinates 0 and 2), labelled on
// half the space only (x0 > 0): with the mirror the student learns the other half too; without,
// it does not.
TEST(Distill, TheMirrorCarriesTheFitToTheMirroredHalf) {
  Policy teacher = random_policy(11);
  teacher.mlp().params() *= 3.0f;
  const std::vector<int> flip{0, 2};
  auto mirrored = [&](std::vector<float> x) {
    for (std::size_t i = 0; i < x.size() / 5; ++i)
      for (int c : flip) x[i * 5 + c] = -x[i * 5 + c];
    return x;
  };
  auto odd_labels = [&](const std::vector<float>& x) {  // (t(x) - t(Mx)) / 2
    const int n = static_cast<int>(x.size() / 5);
    std::vector<float> a(n), b(n);
    const std::vector<float> mx = mirrored(x);
    teacher.act(x.data(), n, a.data());
    teacher.act(mx.data(), n, b.data());
    for (int i = 0; i < n; ++i) a[i] = 0.5f * (a[i] - b[i]);
    return a;
  };
  auto half = [](const std::vector<float>& x, bool positive) {
    std::vector<float> out;
    for (std::size_t i = 0; i < x.size() / 5; ++i)
      if ((x[i * 5] > 0) == positive) out.insert(out.end(), x.begin() + i * 5, x.begin() + i * 5 + 5);
    return out;
  };
  const std::vector<float> obs = half(random_obs(40000, 12), true), unseen = half(random_obs(4000, 13), false);
  const std::vector<float> labels = odd_labels(obs), unseen_labels = odd_labels(unseen);
  auto error_on_unseen = [&](bool mirror) {
    Policy student = random_policy(14);
    DistillOptions o;
    o.epochs = 30;
    o.lr = 1e-3;
    o.holdout_block = 100;
    if (mirror) o.mirror = flip;
    EXPECT_TRUE(distill(student, obs.data(), labels.data(), labels.size(), o).ok());
    const int n = static_cast<int>(unseen_labels.size());
    std::vector<float> y(n);
    student.act(unseen.data(), n, y.data());
    double e = 0, var = 0;
    for (int i = 0; i < n; ++i) e += (y[i] - unseen_labels[i]) * (y[i] - unseen_labels[i]), var += unseen_labels[i] * unseen_labels[i];
    return e / var;  // relative to the labels' own size
  };
  const double with = error_on_unseen(true), without = error_on_unseen(false);
  EXPECT_LT(with, 0.3) << "with the mirror " << with << ", without " << without;  // measured 0.17
  EXPECT_GT(without, 0.8) << "with the mirror " << with << ", without " << without;  // 1.15
}

TEST(Distill, RefusesBadInputLeavingThePolicyAlone) {
  Policy p = random_policy(8);
  const auto original = p.mlp().params().eval();
  std::vector<float> obs = random_obs(1000, 9), labels(1000, 0.5f);
  DistillOptions o;
  labels[17] = NAN;
  auto r = distill(p, obs.data(), labels.data(), 1000, o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("label 17"), std::string::npos) << r.message();
  labels[17] = 0.5f;
  obs[5 * 3 + 2] = INFINITY;
  r = distill(p, obs.data(), labels.data(), 1000, o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("observation 3"), std::string::npos) << r.message();
  obs[5 * 3 + 2] = 0.0f;
  r = distill(p, obs.data(), labels.data(), 200, o);  // a block of 200 held out, none left
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("too few"), std::string::npos) << r.message();
  o.holdout_block = 10;
  r = distill(p, obs.data(), labels.data(), 250, o);  // 30 held out, 220 < 256 left
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("less than a minibatch"), std::string::npos) << r.message();
  o.mirror = {5};
  r = distill(p, obs.data(), labels.data(), 1000, o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("mirror coordinate 5 is outside the observation (0..4)"), std::string::npos) << r.message();
  o.mirror.clear();
  o.epochs = 0, o.lr = 2;
  r = distill(p, obs.data(), labels.data(), 1000, o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("epochs"), std::string::npos) << r.message();
  EXPECT_NE(r.message().find("lr"), std::string::npos) << r.message();
  EXPECT_EQ(p.mlp().params(), original);
}

}  // namespace
}  // namespace rdip::tqc
