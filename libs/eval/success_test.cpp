#include "core/constants.h"
#include "eval/success.h"

#include <gtest/gtest.h>

namespace rdip::eval {
namespace {

using model::Equilibrium;
using model::State;

// 10 s at 10 ms: a swing toward EP3 that arrives at t = 5 s and stays.
std::vector<State> arriving(double arrive_s, double total_s) {
  std::vector<State> t;
  for (int k = 0; k < static_cast<int>(total_s / 0.01); ++k) {
    const double s = k * 0.01;
    const double a = s < arrive_s ? -kPi * (1 - s / arrive_s) : 0.0;
    t.push_back({0.3, a, 0.0, 0.0, s < arrive_s ? kPi / arrive_s : 0.0, 0.0});
  }
  return t;
}

TEST(Success, ASettledTrajectoryPasses) {
  EXPECT_TRUE(settled(arriving(5.0, 10.0), 0.01, Equilibrium::kUpUp, {}, 2.0));
}

TEST(Success, LeavingTheToleranceInTheLastTwoSecondsFails) {
  auto t = arriving(5.0, 10.0);
  t[950].alpha = 0.2;  // one sample at 9.5 s outside 0.15 rad
  EXPECT_FALSE(settled(t, 0.01, Equilibrium::kUpUp, {}, 2.0));
  auto early = arriving(5.0, 10.0);
  early[700].alpha = 0.2;  // at 7 s: before the last 2 s, so it still passes
  EXPECT_TRUE(settled(early, 0.01, Equilibrium::kUpUp, {}, 2.0));
  auto fast = arriving(5.0, 10.0);
  fast[900].dbeta = 1.5;  // a rate above tolerance counts too
  EXPECT_FALSE(settled(fast, 0.01, Equilibrium::kUpUp, {}, 2.0));
  auto arm = arriving(5.0, 10.0);
  arm[999].dtheta = 2.0;
  EXPECT_FALSE(settled(arm, 0.01, Equilibrium::kUpUp, {}, 2.0));
}

TEST(Success, ArrivingTooLateFails) {
  EXPECT_FALSE(settled(arriving(8.5, 10.0), 0.01, Equilibrium::kUpUp, {}, 2.0));
  EXPECT_FALSE(settled(arriving(1.0, 1.5), 0.01, Equilibrium::kUpUp, {}, 2.0));  // shorter than the hold
}

TEST(Success, AnglesAreComparedAfterWrapping) {
  const State down_wrapped{5.0, kPi - 0.05, 2 * kPi + 0.05, 0, 0, 0};
  EXPECT_TRUE(within(down_wrapped, Equilibrium::kDownDown, {}));
  EXPECT_FALSE(within(down_wrapped, Equilibrium::kDownUp, {}));
  const State down_up{0, -kPi + 0.1, kPi - 0.1, 0, 0, 0};  // beta = pi is beta* = -pi
  EXPECT_TRUE(within(down_up, Equilibrium::kDownUp, {}));
}

}  // namespace
}  // namespace rdip::eval
