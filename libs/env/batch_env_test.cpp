#include "env/batch_env.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/constants.h"
#include "env/batch_env_test_util.h"
#include "env/reward.h"
#include "policy/observation.h"

namespace rdip::env {
namespace {

using model::Equilibrium;
using model::State;

using test::make;

TEST(BatchEnv, ObservationLayoutOfEq13) {
  EnvOptions o;
  BatchEnv env = make(o, 2);
  EXPECT_EQ(env.obs_size(), 10);
  const State x{0.3, -2.0, 1.5, 4.0, -6.0, 9.0};
  env.reset_to(1, x, Equilibrium::kUpDown);
  const float* ob = env.observations() + 10;
  const float expect[10] = {std::sin(0.3f), std::cos(0.3f), std::sin(-2.0f), std::cos(-2.0f),
                            std::sin(1.5f), std::cos(1.5f), 4.0f, -6.0f, 9.0f, 2.0f};
  for (int j = 0; j < 10; ++j) EXPECT_NEAR(ob[j], expect[j], 1e-6) << j;

  o.ep_encoding = policy::EpEncoding::kOneHot;
  o.rate_scale = 0.1;
  BatchEnv hot = make(o, 1);
  EXPECT_EQ(hot.obs_size(), 13);
  hot.reset_to(0, x, Equilibrium::kDownUp);
  const float* oh = hot.observations();
  EXPECT_NEAR(oh[7], -0.6f, 1e-6);
  EXPECT_EQ(oh[9], 0.0f);
  EXPECT_EQ(oh[10], 1.0f);
  EXPECT_EQ(oh[11], 0.0f);
  EXPECT_EQ(oh[12], 0.0f);
}

// policy::mirror_coordinates(): the mirrored state's observation is the observation with those
// coordinates negated, and the mirrored state and input earn the same reward.
TEST(BatchEnv, MirrorCoordinatesNegateWhatTheMirroredStateNegates) {
  const State x{0.3, -2.0, 2.9, 4.0, -6.0, 9.0}, m{-0.3, 2.0, -2.9, -4.0, 6.0, -9.0};
  const std::vector<int> flip = policy::mirror_coordinates();
  for (int ep = 0; ep < 4; ++ep) {
    float ox[13], om[13];
    policy::write_observation<model::StdTrig>(x, ep, policy::EpEncoding::kOneHot, 0.1, ox);
    policy::write_observation<model::StdTrig>(m, ep, policy::EpEncoding::kOneHot, 0.1, om);
    for (int j = 0; j < 13; ++j) {
      const bool flipped = std::find(flip.begin(), flip.end(), j) != flip.end();
      EXPECT_FLOAT_EQ(om[j], flipped ? -ox[j] : ox[j]) << "EP" << ep << " coordinate " << j;
    }
    const auto e = static_cast<Equilibrium>(ep);
    EXPECT_NEAR(reward(x, 12.0, e, RewardForm::kCorrected), reward(m, -12.0, e, RewardForm::kCorrected), 1e-15);
  }
}

TEST(BatchEnv, RewardOneAtRestOnTarget) {
  EnvOptions o;
  BatchEnv env = make(o, 4);
  for (int e = 0; e < 4; ++e) env.reset_to(e, model::equilibrium_state(static_cast<Equilibrium>(e)), static_cast<Equilibrium>(e));
  StepOutput out;
  const float zero[4] = {0, 0, 0, 0};
  env.step(zero, out);
  for (int e = 0; e < 4; ++e) {
    EXPECT_NEAR(out.reward[e], 1.0f, 1e-6) << "EP" << e;
    EXPECT_EQ(out.end[e], EndReason::kNone);
  }
}

TEST(BatchEnv, RewardIsEq16AtTheNextState) {
  EnvOptions o;
  BatchEnv env = make(o, 1);
  env.reset_to(0, {0.1, 0.2, 0.3, 1.0, 2.0, 3.0}, Equilibrium::kUpUp);
  StepOutput out;
  const float a = 0.5f;
  env.step(&a, out);
  EXPECT_NEAR(out.reward[0], reward(env.state(0), 25.0, Equilibrium::kUpUp, RewardForm::kCorrected), 1e-6);
}

TEST(BatchEnv, StartDistributionOfEq15) {
  EnvOptions o;
  o.episode_steps = 1;  // every step ends the episode: each step samples a new start
  BatchEnv env = make(o, 64);
  StepOutput out;
  std::vector<float> zeros(64, 0.0f);
  double lo[6], hi[6], sum[6] = {};
  std::fill(lo, lo + 6, 1e9);
  std::fill(hi, hi + 6, -1e9);
  int targets[4] = {};
  const int rounds = 200;
  for (int k = 0; k < rounds; ++k) {
    for (int i = 0; i < 64; ++i) {
      const State x = env.state(i);
      const double v[6] = {x.theta, x.alpha, x.beta, x.dtheta, x.dalpha, x.dbeta};
      for (int j = 0; j < 6; ++j) lo[j] = std::min(lo[j], v[j]), hi[j] = std::max(hi[j], v[j]), sum[j] += v[j];
      ++targets[static_cast<int>(env.target(i))];
    }
    env.step(zeros.data(), out);
  }
  const double range[6] = {kPi, kPi, kPi, 7, 10, 20};
  const int n = rounds * 64;
  for (int j = 0; j < 6; ++j) {
    EXPECT_GE(lo[j], -range[j]);
    EXPECT_LE(hi[j], range[j]);
    EXPECT_LT(lo[j], -0.99 * range[j]) << j;  // the whole range is used
    EXPECT_GT(hi[j], 0.99 * range[j]) << j;
    EXPECT_NEAR(sum[j] / n, 0.0, 0.05 * range[j]) << j;
  }
  for (int t : targets) EXPECT_NEAR(t, n / 4.0, 0.05 * n);
}

// The option beyond Eq. (15): a fraction of starts at rest near a random equilibrium.
TEST(BatchEnv, StartsAtEquilibriumForTheGivenFraction) {
  EnvOptions o;
  o.episode_steps = 1;
  o.start.at_equilibrium = 0.4;
  BatchEnv env = make(o, 64);
  StepOutput out;
  std::vector<float> zeros(64, 0.0f);
  int near = 0, n = 0, at[4] = {};
  for (int k = 0; k < 100; ++k, env.step(zeros.data(), out))
    for (int i = 0; i < 64; ++i, ++n) {
      const State x = env.state(i);
      for (int e = 0; e < 4; ++e) {
        const State q = model::equilibrium_state(static_cast<model::Equilibrium>(e));
        if (std::abs(model::wrap_angle(x.alpha - q.alpha)) <= 0.05 && std::abs(model::wrap_angle(x.beta - q.beta)) <= 0.05 &&
            std::abs(x.theta) <= 0.05 && std::abs(x.dtheta) <= 0.05 && std::abs(x.dalpha) <= 0.05 &&
            std::abs(x.dbeta) <= 0.05)
          ++near, ++at[e];
      }
    }
  EXPECT_NEAR(near, 0.4 * n, 0.04 * n);  // an Eq. (15) draw lands this close with probability ~1e-9
  for (int c : at) EXPECT_NEAR(c, 0.1 * n, 0.03 * n);
  o.start.at_equilibrium = 1.5;
  EXPECT_FALSE(o.validate().empty());
}

// The other option beyond Eq. (15): a fraction of starts near the episode's own target.
TEST(BatchEnv, StartsNearTheTargetForTheGivenFraction) {
  EnvOptions o;
  o.episode_steps = 1;
  o.start.at_target = 0.3;
  o.start.at_equilibrium = 0.2;
  o.start.target_angle = 0.2, o.start.target_rate = 0.5;
  BatchEnv env = make(o, 64);
  StepOutput out;
  std::vector<float> zeros(64, 0.0f);
  int near_target = 0, at_rest_elsewhere = 0, n = 0, per_target[4] = {};
  for (int k = 0; k < 100; ++k, env.step(zeros.data(), out))
    for (int i = 0; i < 64; ++i, ++n) {
      const State x = env.state(i);
      const int ep = static_cast<int>(env.target(i));
      const State q = model::equilibrium_state(env.target(i));
      const bool wide = std::abs(model::wrap_angle(x.alpha - q.alpha)) <= 0.2 &&
                        std::abs(model::wrap_angle(x.beta - q.beta)) <= 0.2 && std::abs(x.theta) <= 0.2 &&
                        std::abs(x.dtheta) <= 0.5 && std::abs(x.dalpha) <= 0.5 && std::abs(x.dbeta) <= 0.5;
      const bool tight = wide && std::abs(x.dtheta) <= 0.05 && std::abs(x.dalpha) <= 0.05 &&
                         std::abs(x.dbeta) <= 0.05 && std::abs(x.theta) <= 0.05;
      if (wide && !tight) ++near_target, ++per_target[ep];
      if (!wide && std::abs(x.dtheta) <= 0.05 && std::abs(x.dalpha) <= 0.05 && std::abs(x.dbeta) <= 0.05)
        ++at_rest_elsewhere;
    }
  // A wide start is tight with probability (0.1)^4 ~ 1e-4; an at-equilibrium start lands on its
  // target a quarter of the time, so 0.2 * 3/4 of the starts are at rest elsewhere.
  EXPECT_NEAR(near_target, 0.3 * n, 0.04 * n);
  for (int c : per_target) EXPECT_NEAR(c, 0.075 * n, 0.03 * n);
  EXPECT_NEAR(at_rest_elsewhere, 0.15 * n, 0.03 * n);
  o.start.at_target = 0.9;
  ASSERT_FALSE(o.validate().empty());
  EXPECT_NE(o.validate()[0].find("at most 1"), std::string::npos) << o.validate()[0];
}

std::vector<float> run_episode(const EnvOptions& o, int n, int steps, int watch) {
  BatchEnv env = make(o, n);
  StepOutput out;
  std::vector<float> trace, actions(n);
  for (int k = 0; k < steps; ++k) {
    for (int i = 0; i < n; ++i) actions[i] = std::sin(0.1f * k + i);
    env.step(actions.data(), out);
    trace.insert(trace.end(), out.next_obs.begin() + watch * env.obs_size(),
                 out.next_obs.begin() + (watch + 1) * env.obs_size());
    trace.push_back(out.reward[watch]);
  }
  return trace;
}

TEST(BatchEnv, SameSeedSameEpisodeDifferentSeedDifferentEpisode) {
  EnvOptions o;
  o.seed = 7;
  const auto a = run_episode(o, 3, 200, 1);
  const auto b = run_episode(o, 3, 200, 1);
  EXPECT_EQ(a, b);
  o.seed = 8;
  const auto c = run_episode(o, 3, 200, 1);
  EXPECT_NE(a, c);
}

// Instance k uses seed + k: instance 1 of seed 7 starts as instance 0 of seed 8.
TEST(BatchEnv, InstanceKUsesSeedPlusK) {
  EnvOptions o;
  o.seed = 7;
  BatchEnv a = make(o, 3);
  o.seed = 8;
  BatchEnv b = make(o, 1);
  const State xa = a.state(1), xb = b.state(0);
  EXPECT_EQ(xa.alpha, xb.alpha);
  EXPECT_EQ(xa.dbeta, xb.dbeta);
  EXPECT_EQ(a.target(1), b.target(0));
}

TEST(BatchEnv, TruncatesAtTheEpisodeLength) {
  EnvOptions o;
  BatchEnv env = make(o, 1);
  env.reset_to(0, model::equilibrium_state(Equilibrium::kDownDown), Equilibrium::kDownDown);
  StepOutput out;
  const float zero = 0;
  for (int k = 1; k < 1000; ++k) {
    env.step(&zero, out);
    ASSERT_EQ(out.end[0], EndReason::kNone) << k;
  }
  env.step(&zero, out);
  EXPECT_EQ(out.end[0], EndReason::kTruncated);
  EXPECT_FALSE(out.terminal(0));
  EXPECT_EQ(out.episode_length[0], 1000);
  EXPECT_NEAR(out.episode_return[0], 1000.0f, 1e-2);  // at rest on target all along
  EXPECT_EQ(env.episode_step(0), 0);
  EXPECT_EQ(env.stats().truncations, 1u);
}

TEST(BatchEnv, ArmSpeedLimitTerminates) {
  EnvOptions o;
  o.limits.max_arm_speed = 5.2;
  o.termination_reward = -3.0;
  BatchEnv env = make(o, 1);
  env.reset_to(0, model::equilibrium_state(Equilibrium::kDownDown), Equilibrium::kDownDown);
  StepOutput out;
  const float full = 1.0f;  // 50 rad/s^2: 0.5 rad/s per step, past 5.2 rad/s at step 11
  int k = 0;
  do {
    env.step(&full, out);
    ++k;
  } while (out.end[0] == EndReason::kNone && k < 100);
  EXPECT_EQ(out.end[0], EndReason::kTerminated);
  EXPECT_TRUE(out.terminal(0));
  EXPECT_EQ(k, 11);
  EXPECT_EQ(out.reward[0], -3.0f);
  EXPECT_EQ(env.stats().terminations, 1u);
}

TEST(BatchEnv, ActionsAreClippedAndScaled) {
  EnvOptions o;
  BatchEnv env = make(o, 2);
  env.reset_to(0, {}, Equilibrium::kUpUp);
  env.reset_to(1, {}, Equilibrium::kUpUp);
  StepOutput out;
  const float a[2] = {7.0f, -0.5f};
  env.step(a, out);
  EXPECT_NEAR(env.state(0).dtheta, 50.0 * 0.01, 1e-12);
  EXPECT_NEAR(env.state(1).dtheta, -25.0 * 0.01, 1e-12);
}

TEST(BatchEnv, NonFiniteStateIsFlaggedCountedAndReset) {
  EnvOptions o;
  o.limits = {};
  o.limits.max_arm_speed = 0;
  o.limits.max_pendulum_speed = 0;
  BatchEnv env = make(o, 3);
  StepOutput out;
  const float a[3] = {0.0f, std::nanf(""), 0.0f};
  env.step(a, out);
  EXPECT_EQ(out.end[1], EndReason::kNonFinite);
  EXPECT_EQ(out.end[0], EndReason::kNone);
  EXPECT_EQ(env.stats().nonfinite_resets, 1u);
  for (float v : out.next_obs) EXPECT_TRUE(std::isfinite(v));
  for (float v : out.reward) EXPECT_TRUE(std::isfinite(v));
  for (int j = 0; j < env.obs_size() * 3; ++j) EXPECT_TRUE(std::isfinite(env.observations()[j]));
  EXPECT_EQ(env.episode_step(1), 0);
  // A state that overflows to Inf within the physics (absurd input scale) is caught the same way.
  o.u_max = 1e306;
  BatchEnv wild = make(o, 1);
  const float one = 1.0f;
  wild.step(&one, out);
  wild.step(&one, out);
  EXPECT_EQ(out.end[0], EndReason::kNonFinite);
  EXPECT_GE(wild.stats().nonfinite_resets, 1u);
}

TEST(BatchEnv, FastKernelMatchesReferenceKernel) {
  EnvOptions o;
  o.seed = 3;
  const auto fast = run_episode(o, 5, 150, 2);
  o.reference_kernel = true;
  const auto ref = run_episode(o, 5, 150, 2);
  ASSERT_EQ(fast.size(), ref.size());
  for (std::size_t j = 0; j < fast.size(); ++j) EXPECT_NEAR(fast[j], ref[j], 1e-4) << j;
}

TEST(BatchEnv, SnapshotResumesTheSameEpisodes) {
  EnvOptions o;
  o.seed = 21;
  o.episode_steps = 50;  // several resets within the run
  BatchEnv a = make(o, 4), b = make(o, 4);
  StepOutput oa, ob;
  std::vector<float> act(4, 0.4f);
  for (int k = 0; k < 120; ++k) a.step(act.data(), oa);
  BinaryWriter w;
  a.save(w);
  BinaryReader r(w.bytes());
  ASSERT_TRUE(b.load(r).ok());
  for (int k = 0; k < 120; ++k) {
    a.step(act.data(), oa);
    b.step(act.data(), ob);
    ASSERT_EQ(oa.next_obs, ob.next_obs) << k;
    ASSERT_EQ(oa.reward, ob.reward) << k;
  }
  EXPECT_EQ(a.stats().episodes, b.stats().episodes);
  BatchEnv c = make(o, 3);
  BinaryReader r2(w.bytes());
  EXPECT_FALSE(c.load(r2).ok());
}

TEST(BatchEnv, InvalidOptionsAreNamed) {
  EnvOptions o;
  o.substeps = 0;
  o.u_max = -1;
  o.fixed_target = 5;
  o.params.M1 = -1;
  auto env = BatchEnv::create(o, 4);
  ASSERT_FALSE(env.ok());
  for (const char* s : {"substeps must be >= 1", "u_max must be > 0", "fixed_target", "M1 must be > 0"})
    EXPECT_NE(env.message().find(s), std::string::npos) << env.message();
  EXPECT_FALSE(BatchEnv::create(EnvOptions{}, 0).ok());
}

}  // namespace
}  // namespace rdip::env
