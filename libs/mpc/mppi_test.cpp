#include "mpc/mppi.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "control/policy_controller.h"
#include "core/constants.h"
#include "env/batch_env.h"

namespace rdip::mpc {
namespace {

// Return over `steps` agent steps from x toward ep with actions from `act`.
template <class Act>
double episode_return(const env::EnvOptions& e, const model::State& x, model::Equilibrium ep, int steps, Act act) {
  auto w = env::BatchEnv::create(e, 1);
  EXPECT_TRUE(w.ok());
  w->reset_to(0, x, ep);
  env::StepOutput out;
  double ret = 0;
  for (int k = 0; k < steps; ++k) {
    float a = static_cast<float>(act(w->state(0)));
    w->step(&a, out);
    ret += out.reward[0];
    if (out.done(0)) break;
  }
  return ret;
}

MppiOptions small() {
  MppiOptions o;
  o.samples = 32, o.horizon = 40, o.sigma = 0.4, o.seed = 3;
  return o;
}

TEST(Mppi, OptionsNameEveryProblem) {
  MppiOptions o;
  o.samples = 1, o.horizon = 0, o.iterations = 0, o.knot_steps = 0, o.sigma = 0, o.temperature = -1;
  auto m = Mppi::create(env::EnvOptions{}, o);
  ASSERT_FALSE(m.ok());
  for (const char* f : {"samples", "horizon", "iterations", "knot_steps", "sigma", "temperature"})
    EXPECT_NE(m.message().find(f), std::string::npos) << f << ": " << m.message();
}

// Down-down with both pendulums swinging: left alone they keep swinging (c1, c2 are tiny), the
// planner damps them through the arm and earns more of Eq. (16).
TEST(Mppi, DampsASwingBetterThanDoingNothing) {
  const env::EnvOptions e;
  const model::State x{0.0, -kPi + 1.5, 1.0, 0.0, 0.0, 0.0};
  MppiOptions o = small();
  o.samples = 64, o.horizon = 80;
  auto m = Mppi::create(e, o);
  ASSERT_TRUE(m.ok()) << m.message();
  const double idle = episode_return(e, x, model::Equilibrium::kDownDown, 300, [](const model::State&) { return 0.0; });
  const double planned = episode_return(e, x, model::Equilibrium::kDownDown, 300,
                                        [&](const model::State& s) { return m->act(s, model::Equilibrium::kDownDown); });
  EXPECT_GT(planned, idle + 50) << "planned " << planned << ", idle " << idle;  // measured: 206 vs 68
}

// Same seed, same actions; a reset plan starts from zero again.
TEST(Mppi, IsDeterministicForASeed) {
  const env::EnvOptions e;
  const model::State x{0.1, -2.8, 0.3, 0.5, 1.0, -1.0};
  auto a = Mppi::create(e, small());
  auto b = Mppi::create(e, small());
  ASSERT_TRUE(a.ok() && b.ok());
  for (int k = 0; k < 3; ++k) EXPECT_EQ(a->act(x, model::Equilibrium::kUpUp), b->act(x, model::Equilibrium::kUpUp));
}

// With a prior, the result is the prior's action plus the plan; where the prior is locked (the
// LQR catch) it is the prior's action exactly, and rollouts apply locked actions unchanged: a
// prior locked everywhere leaves nothing to plan (the plan stays zero).
TEST(Mppi, LockedPriorActsUnchanged) {
  const env::EnvOptions e;
  int calls = 0;
  Prior locked_prior = [&](const env::BatchEnv& env, bool, float* a, char* locked) {
    ++calls;
    for (int i = 0; i < env.size(); ++i) a[i] = 0.25f, locked[i] = 1;
  };
  auto m = Mppi::create(e, small(), locked_prior);
  ASSERT_TRUE(m.ok());
  const model::State x{0, 0.05, -0.05, 0, 0, 0};
  EXPECT_EQ(m->act(x, model::Equilibrium::kUpUp, 0.25, true), 0.25);
  EXPECT_EQ(calls, 0);  // no planning where the real step is locked
  EXPECT_DOUBLE_EQ(m->act(x, model::Equilibrium::kUpUp, 0.25, false), 0.25);  // every rollout locked: plan 0
  EXPECT_EQ(calls, small().horizon);
}

// The planner refines a stabilising prior rather than replacing it: with the LQR about EP3 as
// the prior from a start it holds, the planned controller holds too and earns about as much.
TEST(Mppi, KeepsWhatAGoodPriorEarns) {
  const env::EnvOptions e;
  auto lqr = control::catch_lqr(e, {});
  ASSERT_TRUE(lqr.ok()) << lqr.message();
  const auto ep = model::Equilibrium::kUpUp;
  auto lqr_action = [&](const model::State& s) { return std::clamp(lqr->control(s, ep) / e.u_max, -1.0, 1.0); };
  Prior prior = [&](const env::BatchEnv& env, bool, float* a, char* locked) {
    for (int i = 0; i < env.size(); ++i) a[i] = static_cast<float>(lqr_action(env.state(i))), locked[i] = 0;
  };
  auto m = Mppi::create(e, small(), prior);
  ASSERT_TRUE(m.ok());
  const model::State x{0.0, 0.05, -0.05, 0.0, 0.0, 0.0};
  const double alone = episode_return(e, x, ep, 150, lqr_action);
  const double planned =
      episode_return(e, x, ep, 150, [&](const model::State& s) { return m->act(s, ep, lqr_action(s)); });
  EXPECT_GT(alone, 140);
  EXPECT_GT(planned, alone - 3) << "planned " << planned << ", LQR alone " << alone;
}

}  // namespace
}  // namespace rdip::mpc
