#include "es/es.h"

#include <gtest/gtest.h>

#include <cmath>
#include <mutex>
#include <set>
#include <sstream>

namespace rdip::es {
namespace {

// -|theta - target|^2: the maximum at target.
Objective quadratic(const std::vector<float>& target) {
  return [target](int, const std::vector<float>& p, std::uint64_t) -> Result<double> {
    double s = 0;
    for (std::size_t i = 0; i < p.size(); ++i) s -= double(p[i] - target[i]) * (p[i] - target[i]);
    return s;
  };
}

double distance(const std::vector<float>& a, const std::vector<float>& b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += double(a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(s);
}

TEST(Es, ClimbsAQuadratic) {
  const std::vector<float> target{1.0f, -2.0f, 0.5f, 3.0f, 0.0f, -1.0f};
  EsOptions o;
  o.pairs = 8, o.sigma = 0.1, o.lr = 0.05, o.seed = 3;
  auto es = Es::create(std::vector<float>(6, 0.0f), o);
  ASSERT_TRUE(es.ok()) << es.message();
  const double d0 = distance(es->params(), target);
  for (int k = 0; k < 300; ++k) ASSERT_TRUE(es->step(quadratic(target)).ok());
  EXPECT_EQ(es->iteration(), 300);
  EXPECT_LT(distance(es->params(), target), 0.1 * d0);
}

// step_gradient: Adam along an exact gradient (libs/apg's role), on the episode seed step would
// use; a gradient of the wrong size is refused and leaves theta as it was.
TEST(Es, StepGradientClimbsAQuadraticAndRefusesAWrongSize) {
  const std::vector<float> target{1.0f, -2.0f, 0.5f, 3.0f};
  EsOptions o;
  o.lr = 0.05, o.seed = 3;
  auto es = Es::create(std::vector<float>(4, 0.0f), o);
  auto twin = Es::create(std::vector<float>(4, 0.0f), o);
  ASSERT_TRUE(es.ok() && twin.ok());
  std::uint64_t seen = 0, used = 1;
  ASSERT_TRUE(twin->step([&](int, const std::vector<float>&, std::uint64_t seed) -> Result<double> {
    used = seed;
    return 0.0;
  }).ok());
  const double d0 = distance(es->params(), target);
  for (int k = 0; k < 200; ++k) {
    auto it = es->step_gradient([&](const std::vector<float>& p, std::uint64_t seed) -> Result<ScoreGradient> {
      if (k == 0) seen = seed;
      ScoreGradient g;
      for (std::size_t i = 0; i < p.size(); ++i) {
        g.score -= double(p[i] - target[i]) * (p[i] - target[i]);
        g.gradient.push_back(-2.0f * (p[i] - target[i]));
      }
      return g;
    });
    ASSERT_TRUE(it.ok()) << it.message();
    EXPECT_EQ(it->iteration, k + 1);
  }
  EXPECT_EQ(seen, used);
  EXPECT_LT(distance(es->params(), target), 0.05 * d0);
  const std::vector<float> before = es->params();
  auto bad = es->step_gradient([](const std::vector<float>&, std::uint64_t) -> Result<ScoreGradient> {
    return ScoreGradient{0.0, {1.0f}};
  });
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("the gradient has 1 entries for 4 parameters"), std::string::npos) << bad.message();
  EXPECT_EQ(es->params(), before);
  EXPECT_EQ(es->iteration(), 200);
}

// The same run whatever the number of workers; every evaluation of an iteration on one episode
// seed, a new one each iteration; workers' indices in range.
TEST(Es, DeterministicWhateverTheThreadsWithCommonEpisodes) {
  const std::vector<float> target(50, 0.3f);
  std::vector<std::vector<float>> results;
  for (int threads : {1, 3}) {
    EsOptions o;
    o.pairs = 5, o.sigma = 0.05, o.lr = 0.01, o.threads = threads, o.seed = 9;
    auto es = Es::create(std::vector<float>(50, 0.0f), o);
    ASSERT_TRUE(es.ok());
    std::set<std::uint64_t> seeds_of_all;
    for (int k = 0; k < 4; ++k) {
      std::mutex m;
      std::set<std::uint64_t> seeds;
      std::set<int> workers;
      const Objective base = quadratic(target);
      auto r = es->step([&](int w, const std::vector<float>& p, std::uint64_t seed) {
        {
          std::lock_guard<std::mutex> lock(m);
          seeds.insert(seed), workers.insert(w);
        }
        return base(w, p, seed);
      });
      ASSERT_TRUE(r.ok());
      EXPECT_EQ(seeds.size(), 1u);
      EXPECT_EQ(*seeds.begin(), r->episode_seed);
      seeds_of_all.insert(r->episode_seed);
      EXPECT_GE(*workers.begin(), 0);
      EXPECT_LT(*workers.rbegin(), threads);
      EXPECT_LE(r->worst_score, r->mean_score);
      EXPECT_LE(r->mean_score, r->best_score);
      EXPECT_GT(r->step_norm, 0);
    }
    EXPECT_EQ(seeds_of_all.size(), 4u);
    results.push_back(es->params());
  }
  EXPECT_EQ(results[0], results[1]);
}

// Saved after two iterations and resumed in another optimiser, the run ends where the
// uninterrupted one does; a state of another size is refused and leaves the optimiser as it was.
TEST(Es, ResumesExactly) {
  const std::vector<float> target{0.5f, 0.5f, -0.5f};
  EsOptions o;
  o.pairs = 4, o.sigma = 0.1, o.lr = 0.05, o.anchor_decay = 0.1, o.seed = 1;
  auto whole = Es::create({0.0f, 0.0f, 0.0f}, o);
  auto first = Es::create({0.0f, 0.0f, 0.0f}, o);
  ASSERT_TRUE(whole.ok() && first.ok());
  for (int k = 0; k < 5; ++k) ASSERT_TRUE(whole->step(quadratic(target)).ok());
  for (int k = 0; k < 2; ++k) ASSERT_TRUE(first->step(quadratic(target)).ok());
  std::stringstream state;
  ASSERT_TRUE(first->save(state).ok());
  auto resumed = Es::create({7.0f, 7.0f, 7.0f}, o);  // its start is replaced by the saved one
  ASSERT_TRUE(resumed.ok());
  ASSERT_TRUE(resumed->load(state).ok());
  EXPECT_EQ(resumed->iteration(), 2);
  EXPECT_EQ(resumed->start(), std::vector<float>(3, 0.0f));
  for (int k = 0; k < 3; ++k) ASSERT_TRUE(resumed->step(quadratic(target)).ok());
  EXPECT_EQ(resumed->params(), whole->params());

  auto other = Es::create({0.0f, 0.0f}, o);
  ASSERT_TRUE(other.ok());
  std::stringstream again;
  ASSERT_TRUE(first->save(again).ok());
  const Status s = other->load(again);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("es.params"), std::string::npos) << s.message();
  EXPECT_EQ(other->iteration(), 0);
  EXPECT_EQ(other->params(), std::vector<float>(2, 0.0f));
}

// The anchor keeps the optimum between the start and the objective's.
TEST(Es, TheAnchorHoldsNearTheStart) {
  const std::vector<float> target(4, 1.0f);
  EsOptions o;
  o.pairs = 8, o.sigma = 0.1, o.lr = 0.02, o.seed = 5;
  auto free_run = Es::create(std::vector<float>(4, 0.0f), o);
  o.anchor_decay = 50.0;
  auto anchored = Es::create(std::vector<float>(4, 0.0f), o);
  ASSERT_TRUE(free_run.ok() && anchored.ok());
  for (int k = 0; k < 400; ++k) {
    ASSERT_TRUE(free_run->step(quadratic(target)).ok());
    ASSERT_TRUE(anchored->step(quadratic(target)).ok());
  }
  EXPECT_LT(distance(free_run->params(), target), 0.1);
  EXPECT_GT(distance(anchored->params(), target), 0.5);
  EXPECT_LT(distance(anchored->params(), std::vector<float>(4, 0.0f)), distance(target, std::vector<float>(4, 0.0f)));
}

TEST(Es, BadOptionsAndObjectiveErrors) {
  EsOptions o;
  o.pairs = 0, o.sigma = -1, o.threads = 0;
  auto bad = Es::create({1.0f}, o);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("pairs must be in [1, 1024], got 0"), std::string::npos) << bad.message();
  EXPECT_NE(bad.message().find("sigma must be > 0"), std::string::npos) << bad.message();
  EXPECT_NE(bad.message().find("threads must be in [1, 256]"), std::string::npos) << bad.message();
  EXPECT_FALSE(Es::create({}, EsOptions{}).ok());

  EsOptions ok;
  ok.threads = 2;
  auto es = Es::create({1.0f, 2.0f}, ok);
  ASSERT_TRUE(es.ok());
  auto r = es->step([](int, const std::vector<float>&, std::uint64_t) -> Result<double> {
    return Error{"the episodes could not run"};
  });
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.message(), "iteration 1: the episodes could not run");
  EXPECT_EQ(es->iteration(), 0);
  EXPECT_EQ(es->params(), (std::vector<float>{1.0f, 2.0f}));
}

}  // namespace
}  // namespace rdip::es
