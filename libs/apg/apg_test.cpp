#include "apg/apg.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "core/rng.h"
#include "eval/evaluator.h"
#include "apg/test_policy.h"

namespace rdip::apg {
namespace {

using testing::params;
using testing::random_policy;

RolloutOptions options(int episodes, int horizon) {
  RolloutOptions o;
  o.env.start.at_equilibrium = 0.25;
  o.episodes = episodes;
  o.horizon = horizon;
  return o;
}

// The return is the evaluator's (the same starts and targets, the same reward), to the rounding
// of the environment's SIMD sine against std::sin over a short horizon.
TEST(Apg, ReturnIsTheEvaluatorsMeanReturn) {
  policy::Policy p = random_policy(1);
  const RolloutOptions o = options(24, 40);
  auto g = return_gradient(p, o, 4242);
  ASSERT_TRUE(g.ok()) << g.message();
  eval::EvalOptions e;
  e.env = o.env;
  e.env.episode_steps = o.horizon;
  e.reward_episodes = o.episodes;
  auto r = eval::mean_return(p, e, 4242);
  ASSERT_TRUE(r.ok()) << r.message();
  EXPECT_GT(g->mean_return, 1.0);
  EXPECT_NEAR(g->mean_return, *r, 1e-4 * *r);
}

// The backward pass against central differences of the return, along random directions of all
// parameters and along single parameters of each layer.
void check_against_finite_differences(double spread) {
  SCOPED_TRACE("param_spread " + std::to_string(spread));
  policy::Policy p = random_policy(2);
  RolloutOptions o = options(8, 30);
  o.env.param_spread = spread;  // each episode on its own parameters
  auto g = return_gradient(p, o, 99);
  ASSERT_TRUE(g.ok()) << g.message();
  ASSERT_GT(g->gradient_norm, 0.0);
  const std::vector<float> theta = params(p);
  auto J = [&](const std::vector<float>& t) {
    return return_gradient(testing::with_params(p, t), o, 99).value().mean_return;
  };
  Rng rng(7);
  for (int trial = 0; trial < 3; ++trial) {
    std::vector<float> d(theta.size());
    double norm = 0;
    for (float& v : d) v = static_cast<float>(rng.normal()), norm += double(v) * v;
    for (float& v : d) v = static_cast<float>(v / std::sqrt(norm));
    const double eps = 1e-2;
    std::vector<float> plus = theta, minus = theta;
    for (std::size_t i = 0; i < theta.size(); ++i) plus[i] += eps * d[i], minus[i] -= eps * d[i];
    const double fd = (J(plus) - J(minus)) / (2 * eps);
    double analytic = 0;
    for (std::size_t i = 0; i < theta.size(); ++i) analytic += double(g->gradient[i]) * d[i];
    EXPECT_NEAR(analytic, fd, 0.02 * std::abs(fd) + 1e-3) << "direction " << trial;
  }
  // The output bias (the last parameter) and a weight of the first layer.
  for (const std::size_t i : {theta.size() - 1, std::size_t{5}}) {
    const double eps = 1e-2;
    std::vector<float> plus = theta, minus = theta;
    plus[i] += eps, minus[i] -= eps;
    const double fd = (J(plus) - J(minus)) / (2 * eps);
    EXPECT_NEAR(g->gradient[i], fd, 0.02 * std::abs(fd) + 1e-3) << "parameter " << i;
  }
}

TEST(Apg, GradientMatchesFiniteDifferences) {
  for (double spread : {0.0, 0.1}) check_against_finite_differences(spread);  // the model's, or each episode's own
}

TEST(Apg, TheSameWhateverTheThreadCount) {
  policy::Policy p = random_policy(3);
  RolloutOptions o = options(40, 25);
  auto one = return_gradient(p, o, 5);
  o.threads = 2;
  auto two = return_gradient(p, o, 5);
  ASSERT_TRUE(one.ok() && two.ok());
  EXPECT_EQ(one->mean_return, two->mean_return);
  EXPECT_EQ(one->gradient, two->gradient);
}

TEST(Apg, TheClipBoundsTheAdjoint) {
  policy::Policy p = random_policy(4);
  RolloutOptions o = options(16, 60);
  auto exact = return_gradient(p, o, 8);
  ASSERT_TRUE(exact.ok());
  o.adjoint_clip = 0.1 * exact->max_adjoint;
  auto clipped = return_gradient(p, o, 8);
  ASSERT_TRUE(clipped.ok());
  EXPECT_EQ(clipped->mean_return, exact->mean_return);  // the forward pass is untouched
  EXPECT_LT(clipped->gradient_norm, exact->gradient_norm);
}

TEST(Apg, RefusesWhatItCannotDifferentiate) {
  policy::Policy p = random_policy(5);
  RolloutOptions o = options(4, 10);
  o.env.encoders = env::rig_encoders();
  auto r = return_gradient(p, o, 1);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("exact state"), std::string::npos) << r.message();
  o = options(4, 10);
  r = return_gradient(random_policy(5, {16}, 10), o, 1);  // one-hot in its file, 10 inputs
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("10 inputs"), std::string::npos) << r.message();
  o = options(0, 10);
  r = return_gradient(p, o, 1);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("episodes must be >= 1"), std::string::npos) << r.message();
}

}  // namespace
}  // namespace rdip::apg

namespace rdip::apg {
namespace {
// A measurement, not a check (docs/training.md, session 11): how well the gradient of one set of
// episodes carries to another, by horizon and adjoint clip, for the shipped policy or
// $APG_POLICY, on $APG_EPISODES (default 512) episodes per set. Run it with
//   build/libs/apg/apg_test --gtest_also_run_disabled_tests --gtest_filter='ApgProbe.*'
TEST(ApgProbe, DISABLED_GradientAcrossEpisodeSets) {
  const char* path = std::getenv("APG_POLICY");
  auto p = policy::Policy::load(path ? path : RDIP_SOURCE_DIR "/policies/es_s2.rdpol");
  ASSERT_TRUE(p.ok()) << p.message();
  const std::vector<float> theta = params(*p);
  const char* episodes = std::getenv("APG_EPISODES");
  const int n = episodes ? std::atoi(episodes) : 512;
  for (int H : {50, 100, 300}) {
    for (double clip : {0.0, 10.0, 100.0}) {
      RolloutOptions o = options(n, H);
      o.adjoint_clip = clip;
      o.threads = 2;
      auto g = return_gradient(*p, o, 31337);
      auto b = return_gradient(*p, o, 4711);  // other episodes
      ASSERT_TRUE(g.ok() && b.ok());
      double dot = 0;
      for (std::size_t i = 0; i < theta.size(); ++i) dot += double(g->gradient[i]) * b->gradient[i];
      std::printf("H %d clip %g: J %.3f |g| %.3g max adjoint %.3g; cos(g_A, g_B) %.3f\n", H, clip, g->mean_return,
                  g->gradient_norm, g->max_adjoint, dot / (g->gradient_norm * b->gradient_norm));
      for (double eps : {3e-3, 1e-2, 3e-2}) {
        std::vector<float> t = theta;
        for (std::size_t i = 0; i < t.size(); ++i) t[i] += static_cast<float>(eps * g->gradient[i] / g->gradient_norm);
        const policy::Policy q = testing::with_params(*p, t);
        auto ga = return_gradient(q, o, 31337);
        auto gb = return_gradient(q, o, 4711);
        std::printf("   eps %g: same episodes %+.3f, other episodes %+.3f\n", eps, ga->mean_return - g->mean_return,
                    gb->mean_return - b->mean_return);
      }
    }
  }
}
}  // namespace
}  // namespace rdip::apg
