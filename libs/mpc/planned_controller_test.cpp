#include "mpc/planned_controller.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "env/batch_env.h"
#include "model/dynamics.h"
#include "policy/policy.h"

namespace rdip::mpc {
namespace {

MppiOptions small() {
  MppiOptions o;
  o.samples = 24, o.horizon = 30, o.sigma = 0.5;
  return o;
}

// The arm turning at 5 rad/s with the pendulums swinging about down-down, toward EP0: u = 0
// leaves the arm turning.
model::State swinging() {
  model::State x = model::equilibrium_state(model::Equilibrium::kDownDown);
  x.dtheta = 5.0, x.alpha += 0.5, x.dbeta = 2.0;
  return x;
}

TEST(PlannedController, EachPlanIsAFunctionOfItsStateAndSeedAlone) {
  const policy::Policy zero = policy::Policy::zero(10, 1);
  auto pc = PlannedController::create(zero, env::EnvOptions{}, small(), nullptr);
  ASSERT_TRUE(pc.ok()) << pc.message();
  const model::State x = swinging();
  model::State y = x;
  y.dalpha = 3.0;
  const double a1 = pc->act(x, model::Equilibrium::kDownDown, 0.0, false, 7);
  const double b = pc->act(y, model::Equilibrium::kDownDown, 0.0, false, 8);
  const double c = pc->act(x, model::Equilibrium::kDownDown, 0.0, false, 9);
  const double a2 = pc->act(x, model::Equilibrium::kDownDown, 0.0, false, 7);
  EXPECT_EQ(a1, a2);  // nothing carried over from the calls between
  EXPECT_NE(a1, c);   // the seed draws the noise
  EXPECT_NE(a1, b);
  EXPECT_GE(a1, -1.0);
  EXPECT_LE(a1, 1.0);
  // Where the catch has the pendulums the base action is applied as it is.
  EXPECT_EQ(pc->act(x, model::Equilibrium::kDownDown, 0.25, true, 7), 0.25);
  EXPECT_EQ(pc->u_max(), zero.info().u_max);
}

TEST(PlannedController, StopsTheArmWhereItsPriorDoesNot) {
  const policy::Policy zero = policy::Policy::zero(10, 1);
  env::EnvOptions e;
  auto pc = PlannedController::create(zero, e, small(), nullptr);
  ASSERT_TRUE(pc.ok()) << pc.message();
  auto run = [&](bool planned) {
    auto w = env::BatchEnv::create(e, 1);
    EXPECT_TRUE(w.ok());
    w->reset_to(0, swinging(), model::Equilibrium::kDownDown);
    env::StepOutput out;
    double ret = 0;
    for (int k = 0; k < 150; ++k) {
      float a = planned ? static_cast<float>(pc->act(w->state(0), model::Equilibrium::kDownDown, 0.0, false, k)) : 0.0f;
      w->step(&a, out);
      ret += out.reward[0];
    }
    return ret;
  };
  const double alone = run(false), planned = run(true);
  EXPECT_GT(planned, alone + 10.0) << "alone " << alone << ", planned " << planned;
}

TEST(PlannedController, RefusesBadOptionsNamingThem) {
  const policy::Policy zero = policy::Policy::zero(10, 1);
  MppiOptions o = small();
  o.samples = 1;
  auto bad = PlannedController::create(zero, env::EnvOptions{}, o, nullptr);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("samples"), std::string::npos) << bad.message();
  const policy::Policy wrong = policy::Policy::zero(7, 1);  // fits no encoding
  auto misfit = PlannedController::create(wrong, env::EnvOptions{}, small(), nullptr);
  ASSERT_FALSE(misfit.ok());
  EXPECT_NE(misfit.message().find("obs 7"), std::string::npos) << misfit.message();
}

// Experiment driver, not a check (docs/training.md, session 13): how much of a fresh plan's
// correction to the policy is noise. At every 8th step of 16 of the shipped policy's own Eq. (15)
// episodes (400 steps), four fresh plans (the defaults: 64 samples over 1 s) with different seeds;
// half the mean squared difference of two plans is the label noise's variance, the rest of the
// plan's mean squared difference to the policy its systematic correction.
//   build/libs/mpc/mpc_test --gtest_also_run_disabled_tests --gtest_filter='PlannedControllerProbe.*'
TEST(PlannedControllerProbe, DISABLED_LabelNoise) {
  auto policy = policy::Policy::load(RDIP_SOURCE_DIR "/policies/rdip.rdpol");
  ASSERT_TRUE(policy) << policy.message();
  env::EnvOptions e;
  e.ep_encoding = policy->info().ep_encoding;
  e.rate_scale = policy->info().rate_scale, e.u_max = policy->info().u_max;
  e.seed = 424242;
  constexpr int kEnvs = 16, kPlans = 4;
  auto env = env::BatchEnv::create(e, kEnvs);
  auto pc = PlannedController::create(*policy, e, default_planning(), nullptr);
  ASSERT_TRUE(env && pc);
  env::StepOutput out;
  std::vector<float> act(kEnvs);
  double pairs = 0, to_policy = 0, by_second[4] = {};
  long n = 0, n_pairs = 0, n_by_second[4] = {};
  for (int k = 0; k < 400; ++k) {
    policy->act(env->observations(), kEnvs, act.data());
    for (int i = 0; k % 8 == 0 && i < kEnvs; ++i) {
      double a[kPlans];
      for (int j = 0; j < kPlans; ++j)
        a[j] = pc->act(env->state(i), env->target(i), act[i], false, 1000003ull * k + 7919ull * i + j);
      for (int p = 0; p < kPlans; ++p)
        for (int q = p + 1; q < kPlans; ++q) pairs += (a[p] - a[q]) * (a[p] - a[q]), ++n_pairs;
      const double d = (a[0] - act[i]) * (a[0] - act[i]);
      to_policy += d, ++n;
      const int b = std::min(3, env->episode_step(i) / 100);
      by_second[b] += d, ++n_by_second[b];
    }
    env->step(act.data(), out);
  }
  const double noise = pairs / n_pairs / 2;
  std::printf("%ld states: label noise std %.4f, plan - policy RMS %.4f, systematic correction std %.4f\n", n,
              std::sqrt(noise), std::sqrt(to_policy / n), std::sqrt(std::max(0.0, to_policy / n - noise)));
  for (int b = 0; b < 4; ++b)
    std::printf("  second %d: plan - policy RMS %.4f (%ld states)\n", b, std::sqrt(by_second[b] / n_by_second[b]),
                n_by_second[b]);
}

}  // namespace
}  // namespace rdip::mpc
