#include "apg/shac.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <vector>

#include "core/rng.h"
#include "eval/evaluator.h"
#include "apg/test_policy.h"

namespace rdip::apg {
namespace {

policy::Policy small_policy(std::uint64_t seed) { return testing::random_policy(seed); }

ShacOptions small_options() {
  ShacOptions o;
  o.envs = 8;
  o.window = 20;
  o.episode_steps = 30;  // some episodes end inside the second window
  o.critic_hidden = {16};
  o.critic_steps = 4;
  o.critic_batch = 32;
  o.env.start.at_equilibrium = 0.25;
  o.seed = 3;
  return o;
}

using testing::with_params;

// The window objective's gradient (the model, the reward, the network and the critic's value at
// the window's end) against central differences: on a window that runs to its end, and on one
// where every episode reaches its own end (12 steps) inside it.
TEST(Shac, WindowGradientMatchesFiniteDifferences) {
  const policy::Policy p = small_policy(1);
  const auto src = p.mlp().params();
  const std::vector<float> theta(src.data(), src.data() + src.size());
  for (int episode_steps : {30, 12}) {
    ShacOptions o = small_options();
    o.episode_steps = episode_steps;
    auto objective = [&](const std::vector<float>& t, std::vector<float>* grad) {
      auto s = Shac::create(with_params(p, t), o);
      EXPECT_TRUE(s.ok());
      const double j = s->step(false).value().window_objective;  // the actor stays
      if (grad) {
        const auto g = s->policy().mlp().grads();
        grad->assign(g.data(), g.data() + g.size());
      }
      return j;
    };
    std::vector<float> g;
    objective(theta, &g);
    Rng rng(11);
    for (int trial = 0; trial < 3; ++trial) {
      std::vector<float> d(theta.size()), plus = theta, minus = theta;
      double norm = 0;
      for (float& v : d) v = static_cast<float>(rng.normal()), norm += double(v) * v;
      const double eps = 1e-2;
      double analytic = 0;
      for (std::size_t i = 0; i < d.size(); ++i) {
        d[i] = static_cast<float>(d[i] / std::sqrt(norm));
        plus[i] += eps * d[i], minus[i] -= eps * d[i];
        analytic += double(g[i]) * d[i];
      }
      const double fd = (objective(plus, nullptr) - objective(minus, nullptr)) / (2 * eps);
      EXPECT_NEAR(analytic, fd, 0.02 * std::abs(fd) + 1e-3) << "episode_steps " << episode_steps << " direction " << trial;
    }
  }
}

// With the actor frozen the critic learns the start policy's values: at gamma 0.8 and lambda 1
// its targets are the windows' discounted returns (the bootstrap weighs 0.8^20 ~ 0.01), and its
// error on them falls well below their spread.
TEST(Shac, TheCriticLearnsWhileTheActorIsFrozen) {
  const policy::Policy p = small_policy(2);
  ShacOptions o = small_options();
  o.envs = 32;
  o.episode_steps = 200;
  o.critic_steps = 16;
  o.gamma = 0.8;
  o.lambda = 1.0;
  auto s = Shac::create(p, o);
  ASSERT_TRUE(s.ok()) << s.message();
  double first = 0, last = 0;
  for (int k = 0; k < 150; ++k) {
    auto it = s->step(false);
    ASSERT_TRUE(it.ok());
    if (k < 5) first += it->critic_loss / 5;
    if (k >= 100) last += it->critic_loss / 50;
  }
  EXPECT_LT(last, 0.4 * first);
  const auto a = p.mlp().params(), b = s->policy().mlp().params();
  EXPECT_EQ(std::vector<float>(a.data(), a.data() + a.size()), std::vector<float>(b.data(), b.data() + b.size()));
}

// Saved after 3 iterations and loaded into a fresh run, 3 more give the uninterrupted run's state
// byte for byte (actor updates, episode ends and the episodes' own parameters included); a state
// of another size is refused.
TEST(Shac, ResumesExactly) {
  const policy::Policy p = small_policy(4);
  ShacOptions o = small_options();
  o.env.param_spread = 0.1;  // each episode's own parameters are restored too
  auto whole = Shac::create(p, o), first = Shac::create(p, o), second = Shac::create(p, o);
  ASSERT_TRUE(whole.ok() && first.ok() && second.ok());
  for (int k = 0; k < 6; ++k) ASSERT_TRUE(whole->step(k > 0).ok());
  for (int k = 0; k < 3; ++k) ASSERT_TRUE(first->step(k > 0).ok());
  std::stringstream mid;
  ASSERT_TRUE(first->save(mid).ok());
  ASSERT_TRUE(second->load(mid).ok());
  for (int k = 3; k < 6; ++k) ASSERT_TRUE(second->step(true).ok());
  std::stringstream a, b;
  ASSERT_TRUE(whole->save(a).ok() && second->save(b).ok());
  EXPECT_EQ(a.str(), b.str());
  EXPECT_EQ(second->iteration(), 6);
  ShacOptions wider = o;
  wider.envs = 9;
  auto other = Shac::create(p, wider);
  std::stringstream again(a.str());
  const Status s = other->load(again);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("runs 8 episodes, the options 9"), std::string::npos) << s.message();
}

TEST(Shac, RefusesWhatItCannotDifferentiate) {
  ShacOptions o = small_options();
  o.env.latency_steps = 1;
  auto s = Shac::create(small_policy(3), o);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("exact state"), std::string::npos) << s.message();
  o = small_options();
  o.gamma = 1.5;
  s = Shac::create(small_policy(3), o);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("gamma must be in (0, 1]"), std::string::npos) << s.message();
}

}  // namespace
}  // namespace rdip::apg

namespace rdip::apg {
namespace {
double env_or(const char* name, double fallback) {
  const char* v = std::getenv(name);
  return v ? std::atof(v) : fallback;
}
// An experiment, not a check: SHAC from $SHAC_POLICY, $SHAC_WARMUP critic-only iterations, then
// $SHAC_ITERATIONS, validating every 200 on the evaluator's reward; the best into $SHAC_OUT.
TEST(ShacProbe, DISABLED_FromThePolicy) {
  auto p = policy::Policy::load(std::getenv("SHAC_POLICY"));
  ASSERT_TRUE(p.ok()) << p.message();
  ShacOptions o;
  o.env.start.at_equilibrium = env_or("SHAC_AT_REST", 0.25);
  o.actor_lr = env_or("SHAC_LR", 1e-5);
  o.window = static_cast<int>(env_or("SHAC_WINDOW", 32));
  o.envs = static_cast<int>(env_or("SHAC_ENVS", 64));
  o.gamma = env_or("SHAC_GAMMA", 0.99);
  o.seed = static_cast<std::uint64_t>(env_or("SHAC_SEED", 1));
  auto s = Shac::create(*p, o);
  ASSERT_TRUE(s.ok()) << s.message();
  eval::EvalOptions v;
  v.reward_episodes = 400;
  const int warm = static_cast<int>(env_or("SHAC_WARMUP", 2000)), n = static_cast<int>(env_or("SHAC_ITERATIONS", 4000));
  double best = -1;
  for (int k = 1; k <= warm + n; ++k) {
    auto it = s->step(k > warm);
    ASSERT_TRUE(it.ok()) << it.message();
    if (k % 100 == 0) {
      std::string val;
      if (k % 200 == 0) {
        policy::Policy q = s->policy();
        const double m = eval::mean_return(q, v, 777000001).value();
        val = " validation " + std::to_string(m);
        if (k > warm && m > best) best = m, (void)q.save(std::getenv("SHAC_OUT"));
      }
      std::printf("%5d%s: J %.2f critic %.3f V %.1f |g| %.3g ended %d (%.1f)%s\n", k, k > warm ? "" : " warm-up",
                  it->window_objective, it->critic_loss, it->mean_value, it->actor_grad_norm, it->episodes_ended,
                  it->ended_return, val.c_str());
      std::fflush(stdout);
    }
  }
}
}  // namespace
}  // namespace rdip::apg
