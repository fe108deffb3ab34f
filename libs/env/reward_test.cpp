#include "core/constants.h"
#include "env/reward.h"

#include <gtest/gtest.h>

#include <cmath>

namespace rdip::env {
namespace {

using model::Equilibrium;
using model::State;

TEST(Reward, OneAtRestOnEachTarget) {
  for (int e = 0; e < 4; ++e) {
    const auto ep = static_cast<Equilibrium>(e);
    EXPECT_DOUBLE_EQ(reward(model::equilibrium_state(ep), 0.0, ep, RewardForm::kCorrected), 1.0);
    EXPECT_DOUBLE_EQ(reward(model::equilibrium_state(ep), 0.0, ep, RewardForm::kPrinted), 1.0);
  }
}

TEST(Reward, FactorsOfEq16) {
  const State x{0.5, 0.2, -0.3, 1.0, -2.0, 3.0};
  const RewardFactors f = reward_factors(x, -40.0, Equilibrium::kUpUp);
  EXPECT_DOUBLE_EQ(f.u, std::exp(-0.005 * 40.0));
  EXPECT_DOUBLE_EQ(f.theta, 0.5 + 0.5 * std::cos(0.5));
  EXPECT_DOUBLE_EQ(f.alpha, 0.5 + 0.5 * std::cos(0.2));
  EXPECT_DOUBLE_EQ(f.beta, 0.5 + 0.5 * std::cos(-0.3));
  EXPECT_DOUBLE_EQ(f.dtheta, std::exp(-0.02));
  EXPECT_DOUBLE_EQ(f.dalpha, std::exp(-0.04));
  EXPECT_DOUBLE_EQ(f.dbeta, std::exp(-0.06));
  EXPECT_DOUBLE_EQ(combine(f, RewardForm::kCorrected),
                   f.u * f.theta * f.alpha * f.beta * f.dtheta * f.dalpha * f.dbeta);
}

TEST(Reward, TargetsShiftTheAngleFactors) {
  // Down-down state: full alpha and beta factors toward EP0, none toward EP3.
  const State down = model::equilibrium_state(Equilibrium::kDownDown);
  EXPECT_NEAR(reward_factors(down, 0, Equilibrium::kDownDown).alpha, 1.0, 1e-15);
  EXPECT_NEAR(reward_factors(down, 0, Equilibrium::kUpUp).alpha, 0.0, 1e-15);
  EXPECT_NEAR(reward_factors(down, 0, Equilibrium::kDownUp).beta, 0.0, 1e-15);
  // Angles wrap: alpha = pi is the same as -pi.
  const State wrapped{0, kPi, 0, 0, 0, 0};
  EXPECT_NEAR(reward(wrapped, 0, Equilibrium::kDownDown, RewardForm::kCorrected), 1.0, 1e-15);
}

// The printed product ignores beta's angle and the arm's speed; the corrected one does not.
TEST(Reward, PrintedFormDropsRBetaAndRThetaDot) {
  const State beta_off{0, 0, 1.0, 0, 0, 0};
  EXPECT_DOUBLE_EQ(reward(beta_off, 0, Equilibrium::kUpUp, RewardForm::kPrinted), 1.0);
  EXPECT_LT(reward(beta_off, 0, Equilibrium::kUpUp, RewardForm::kCorrected), 0.8);
  const State arm_moving{0, 0, 0, 5.0, 0, 0};
  EXPECT_DOUBLE_EQ(reward(arm_moving, 0, Equilibrium::kUpUp, RewardForm::kPrinted), 1.0);
  EXPECT_DOUBLE_EQ(reward(arm_moving, 0, Equilibrium::kUpUp, RewardForm::kCorrected), std::exp(-0.1));
  const State beta_moving{0, 0, 0, 0, 0, 2.0};
  EXPECT_DOUBLE_EQ(reward(beta_moving, 0, Equilibrium::kUpUp, RewardForm::kPrinted), std::exp(-0.08));
}

TEST(Reward, StaysInUnitInterval) {
  const State far{3.0, 1.0, 2.0, 30.0, -50.0, 80.0};
  for (int e = 0; e < 4; ++e) {
    const double r = reward(far, 50.0, static_cast<Equilibrium>(e), RewardForm::kCorrected);
    EXPECT_GE(r, 0.0);
    EXPECT_LE(r, 1.0);
  }
}

}  // namespace
}  // namespace rdip::env
