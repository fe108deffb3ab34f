#include "control/policy_controller.h"

#include <gtest/gtest.h>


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
// the switch back to the policy needs the state outside twice the catch region.
TEST(PolicyController, FallbackCatchesNearTheTargetWithHysteresis) {
  const State start{0.0, 0.1, -0.1, 0.0, 0.0, 0.0};
  PolicyController with(lqr(), tqc::Policy::zero(13, 1), {});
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

  PolicyControllerOptions off;
  off.fallback = false;
  PolicyController without(lqr(), tqc::Policy::zero(13, 1), off);
  const State fallen = run(without, start, Equilibrium::kUpUp, 3.0);
  EXPECT_FALSE(without.lqr_active());
  EXPECT_FALSE(in_catch_region(fallen, Equilibrium::kUpUp));
}

// Without a policy it is the LQR: the same command as LqrController.
TEST(PolicyController, WithoutAPolicyItIsTheLqr) {
  PolicyController c(lqr(), std::nullopt, {});
  const LqrController ref = lqr();
  const State x{0.1, 0.05, -0.05, 0.2, -0.1, 0.3};
  EXPECT_TRUE(c.lqr_active());
  EXPECT_DOUBLE_EQ(c.command(x, Equilibrium::kUpDown), ref.control(x, Equilibrium::kUpDown));
}

}  // namespace
}  // namespace rdip::control
