#include "control/policy_controller.h"
#include "control/batch_catch.h"

#include <gtest/gtest.h>

#include <cmath>

namespace rdip::control {
namespace {

using model::Equilibrium;
using model::State;

LqrController lqr() {
  auto c = LqrController::create(model::Params{}, LqrOptions{});
  EXPECT_TRUE(c.ok()) << c.message();
  return std::move(c).value();
}

// Closed loop at 100 Hz with the input held for 10 ms, from x toward ep, for `seconds`.
State run(PolicyController& c, State x, Equilibrium ep, double seconds) {
  const auto h = model::coefficients(model::Params{});
  for (int k = 0; k < static_cast<int>(seconds * 100); ++k) {
    const double u = c.command(x, ep);
    for (int j = 0; j < 10; ++j) x = model::rk4_step(h, x, u, 1e-3);
  }
  return x;
}

// With the do-nothing policy the pendulum falls from near EP3 unless the fallback catches it;
// the switch back to the policy needs the state outside twice the catch region (the box rule).
TEST(PolicyController, FallbackCatchesNearTheTargetWithHysteresis) {
  const State start{0.0, 0.1, -0.1, 0.0, 0.0, 0.0};
  PolicyControllerOptions box;
  box.rule = CatchRule::kBox;
  PolicyController with(lqr(), policy::Policy::zero(13, 1), box);
  EXPECT_FALSE(with.lqr_active());
  const State held = run(with, start, Equilibrium::kUpUp, 3.0);
  EXPECT_TRUE(with.lqr_active());
  EXPECT_EQ(with.switches(), 1u);
  EXPECT_TRUE(in_catch_region(held, Equilibrium::kUpUp, 0.02, 0.1));
  // Inside 2x the region but outside 1x: still the LQR.
  (void)with.command(State{0.0, 0.5, 0.0, 0.0, 0.0, 0.0}, Equilibrium::kUpUp);
  EXPECT_TRUE(with.lqr_active());
  (void)with.command(State{0.0, 0.8, 0.0, 0.0, 0.0, 0.0}, Equilibrium::kUpUp);
  EXPECT_FALSE(with.lqr_active());
  EXPECT_EQ(with.switches(), 2u);
  with.reset();
  EXPECT_FALSE(with.lqr_active());

  PolicyControllerOptions off = box;
  off.fallback = false;
  PolicyController without(lqr(), policy::Policy::zero(13, 1), off);
  const State fallen = run(without, start, Equilibrium::kUpUp, 3.0);
  EXPECT_FALSE(without.lqr_active());
  EXPECT_FALSE(in_catch_region(fallen, Equilibrium::kUpUp));
}

// The level rule: the switch enters below catch_level and leaves only above 4x it.
TEST(CatchSwitch, LevelRuleEntersBelowTheLevelAndLeavesAboveFourTimesIt) {
  const LqrController c = lqr();
  PolicyControllerOptions o;
  o.rule = CatchRule::kLevel;
  o.catch_level = 2.0;
  CatchSwitch sw(o);
  const Equilibrium ep = Equilibrium::kUpUp;
  // States along one direction, with level growing as the square of the offset.
  auto at_level = [&](double level) {
    const State unit{0.0, 0.01, 0.0, 0.0, 0.0, 0.0};
    const double s = std::sqrt(level / c.catch_level(unit, ep));
    return State{0.0, 0.01 * s, 0.0, 0.0, 0.0, 0.0};
  };
  EXPECT_FALSE(sw.update(at_level(2.5), ep, c));
  EXPECT_TRUE(sw.update(at_level(1.5), ep, c));
  EXPECT_TRUE(sw.update(at_level(7.5), ep, c));
  EXPECT_FALSE(sw.update(at_level(8.5), ep, c));
  EXPECT_EQ(sw.switches(), 2u);
  o.catch_level = 0;
  EXPECT_FALSE(o.validate().empty());
}

// The level rule follows the LQR's basin where the box does not: about EP3 the LQR, on the
// nonlinear model with the input held 10 ms, holds every start below level 2, but only a part
// of the starts in the default 0.35 rad / 4 rad/s box.
TEST(CatchSwitch, BelowLevelTwoTheLqrHoldsEp3WhereTheBoxOftenFails) {
  const LqrController c = lqr();
  const auto h = model::coefficients(model::Params{});
  const Equilibrium ep = Equilibrium::kUpUp;
  unsigned seed = 7u;
  auto uniform = [&](double a) {
    seed = seed * 1664525u + 1013904223u;
    return a * (2.0 * (seed >> 8) / double(1u << 24) - 1.0);
  };
  auto holds = [&](State x) {
    for (int k = 0; k < 300; ++k) {
      const double u = c.control(x, ep);
      for (int j = 0; j < 10; ++j) x = model::rk4_step(h, x, u, 1e-3);
    }
    return in_catch_region(x, ep, 0.05, 0.5);
  };
  int level_starts = 0, level_held = 0, box_starts = 0, box_held = 0;
  while (level_starts < 40 || box_starts < 40) {
    const State x{uniform(0.35), uniform(0.35), uniform(0.35), uniform(4.0), uniform(4.0), uniform(4.0)};
    if (c.catch_level(x, ep) < 2.0 && level_starts < 40) ++level_starts, level_held += holds(x);
    if (in_catch_region(x, ep) && box_starts < 40) ++box_starts, box_held += holds(x);
  }
  EXPECT_EQ(level_held, level_starts);
  EXPECT_LT(box_held, box_starts / 2);
}

// Without a policy it is the LQR: the same command as LqrController.
TEST(PolicyController, WithoutAPolicyItIsTheLqr) {
  PolicyController c(lqr(), std::nullopt, {});
  const LqrController ref = lqr();
  const State x{0.1, 0.05, -0.05, 0.2, -0.1, 0.3};
  EXPECT_TRUE(c.lqr_active());
  EXPECT_DOUBLE_EQ(c.command(x, Equilibrium::kUpDown), ref.control(x, Equilibrium::kUpDown));
}

// The catch's LQR is designed on the controller's model (its --params), not on Table 2 when
// told another, and never on the plant's parameters in the environment.
TEST(CatchLqr, IsDesignedOnTheControllersModel) {
  env::EnvOptions e;
  e.params.L1 *= 1.07;  // the plant: ignored by the design
  PolicyControllerOptions table2, rig;
  rig.lqr_model.M1 *= 1.12;
  rig.lqr_model.L1 *= 1.07;
  LqrOptions o;
  o.dt = e.dt * e.substeps;
  o.u_max = e.u_max;
  auto a = catch_lqr(e, table2), b = catch_lqr(e, rig);
  auto direct_table2 = LqrController::create(model::Params{}, o), direct_rig = LqrController::create(rig.lqr_model, o);
  ASSERT_TRUE(a && b && direct_table2 && direct_rig);
  const auto ep = model::Equilibrium::kUpUp;
  EXPECT_TRUE(a->gain(ep) == direct_table2->gain(ep));
  EXPECT_TRUE(b->gain(ep) == direct_rig->gain(ep));
  EXPECT_GT((a->gain(ep) - b->gain(ep)).norm(), 1e-3 * a->gain(ep).norm());
}

// A switch that is on stays on in the hysteresis band (above the level it switched on below,
// below four times it); one that starts off there leaves the policy acting. So a checkpoint
// must carry the switches: restored, the catch acts as before; lost, it does not.
TEST(BatchCatch, RestoredSwitchesKeepTheLqrActingInTheHysteresisBand) {
  env::EnvOptions e;
  PolicyControllerOptions o;  // level rule, level 2
  auto lqr = catch_lqr(e, o);
  ASSERT_TRUE(lqr);
  const Equilibrium ep = Equilibrium::kUpUp;
  State near = model::equilibrium_state(ep);
  near.alpha += 0.01, near.beta -= 0.01;
  // The same direction scaled to level 4 (in the band 2..8): the level is quadratic in the error.
  const double scale = std::sqrt(4.0 / lqr->catch_level(near, ep));
  State band = model::equilibrium_state(ep);
  band.alpha += 0.01 * scale, band.beta -= 0.01 * scale;
  ASSERT_NEAR(lqr->catch_level(band, ep), 4.0, 1e-6);
  auto env = env::BatchEnv::create(e, 1);
  ASSERT_TRUE(env);
  auto on = BatchCatch::create(e, 1, o, {3}), fresh = BatchCatch::create(e, 1, o, {3}), restored = BatchCatch::create(e, 1, o, {3});
  ASSERT_TRUE(on && fresh && restored);
  const float policy_action = 0.25f;
  float applied = 0;
  env->reset_to(0, near, ep);
  on->apply(*env, &policy_action, &applied);
  ASSERT_EQ(on->states(), std::vector<std::uint8_t>{1});
  ASSERT_TRUE(restored->restore(on->states()));
  env->reset_to(0, band, ep);
  float kept = 0, lost = 0, back = 0;
  on->apply(*env, &policy_action, &kept);
  fresh->apply(*env, &policy_action, &lost);
  restored->apply(*env, &policy_action, &back);
  EXPECT_NE(kept, policy_action);  // the LQR still acts
  EXPECT_EQ(back, kept);
  EXPECT_EQ(lost, policy_action);  // a switch that starts off leaves the policy acting
  EXPECT_FALSE(restored->restore({1, 0}));  // another batch's switches
}

}  // namespace
}  // namespace rdip::control
