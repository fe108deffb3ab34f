#include "safety.h"

#include <gtest/gtest.h>

#include <cmath>

namespace rdip::bridge {
namespace {

constexpr double kDt = 1e-3;

// A toy arm: theta' integrates the governor's u when the motor is enabled.
struct Arm {
  double w = 0.0;
  void apply(const SafetyOutput& o) { w += (o.enable ? o.u : 0.0) * kDt; }
};

TEST(Safety, MotorIsDrivenOnlyWhenActive) {
  SafetyGovernor g(SafetyConfig{}, kDt);
  SafetyInputs in;
  in.command = 10.0;
  in.command_age = 0.0;
  auto o = g.step(in);
  EXPECT_EQ(o.state, Lifecycle::kInactive);
  EXPECT_FALSE(o.enable);
  in.request = Transition::kActivate;
  o = g.step(in);
  EXPECT_EQ(o.state, Lifecycle::kActive);
  EXPECT_TRUE(o.enable);
  EXPECT_DOUBLE_EQ(o.u, 10.0);
  in.request = Transition::kDeactivate;
  in.dtheta = 1.0;
  o = g.step(in);
  EXPECT_EQ(o.state, Lifecycle::kStopping);
  EXPECT_DOUBLE_EQ(o.u, -20.0);  // ramps at stop_decel
  in.request.reset();
  in.dtheta = 0.0;
  o = g.step(in);
  EXPECT_EQ(o.state, Lifecycle::kInactive);
  EXPECT_FALSE(o.enable);
}

TEST(Safety, StaleCommandRampsToRestUnderTheBoundedDeceleration) {
  SafetyConfig c;
  SafetyGovernor g(c, kDt);
  Arm arm{5.0};
  SafetyInputs in;
  in.request = Transition::kActivate;
  in.command = 30.0;
  in.command_age = 0.0;
  g.step(in);
  in.request.reset();
  in.command_age = 0.2;  // stale
  int steps = 0;
  for (; steps < 2000 && std::abs(arm.w) > 1e-9; ++steps) {
    in.dtheta = arm.w;
    const auto o = g.step(in);
    EXPECT_TRUE(o.flags & kFlagCommandStale);
    EXPECT_LE(std::abs(o.u), c.stop_decel + 1e-12);
    arm.apply(o);
  }
  EXPECT_NEAR(steps, 250, 2);  // 5 rad/s at 20 rad/s^2
  EXPECT_EQ(g.counters().stale_events, 1u);
  EXPECT_EQ(g.state(), Lifecycle::kActive);  // a fresh command resumes control
}

TEST(Safety, SpeedLimitTripsToFaultWhichNeedsResetAtRest) {
  SafetyGovernor g(SafetyConfig{}, kDt);
  SafetyInputs in;
  in.request = Transition::kActivate;
  in.command = 50.0;
  in.command_age = 0.0;
  g.step(in);
  in.request.reset();
  in.dtheta = 25.5;
  auto o = g.step(in);
  EXPECT_EQ(o.state, Lifecycle::kFault);
  EXPECT_LT(o.u, 0.0);
  EXPECT_TRUE(o.flags & kFlagSpeedTrip);
  EXPECT_EQ(g.counters().speed_trips, 1u);
  EXPECT_EQ(g.counters().rig_faults, 0u);  // the measured speed tripped it, not the rig
  EXPECT_DOUBLE_EQ(g.counters().last_trip_dtheta, 25.5);
  in.request = Transition::kActivate;  // refused in FAULT
  EXPECT_EQ(g.step(in).state, Lifecycle::kFault);
  in.request = Transition::kReset;  // refused until at rest
  EXPECT_EQ(g.step(in).state, Lifecycle::kFault);
  in.dtheta = 0.0;
  EXPECT_EQ(g.step(in).state, Lifecycle::kInactive);
}

TEST(Safety, TheRigsOwnFaultTripsAndIsCountedApart) {
  SafetyGovernor g(SafetyConfig{}, kDt);
  SafetyInputs in;
  in.request = Transition::kActivate;
  in.command = 10.0;
  in.command_age = 0.0;
  g.step(in);
  in.request.reset();
  in.dtheta = 3.0;  // well inside the limit
  in.rig_fault = true;
  EXPECT_EQ(g.step(in).state, Lifecycle::kFault);
  EXPECT_EQ(g.counters().speed_trips, 1u);
  EXPECT_EQ(g.counters().rig_faults, 1u);
  EXPECT_DOUBLE_EQ(g.counters().last_trip_dtheta, 3.0);
}

TEST(Safety, AccelerationIsClampedAndCounted) {
  SafetyGovernor g(SafetyConfig{}, kDt);
  SafetyInputs in;
  in.request = Transition::kActivate;
  in.command = -80.0;
  in.command_age = 0.0;
  const auto o = g.step(in);
  EXPECT_DOUBLE_EQ(o.u, -50.0);
  EXPECT_TRUE(o.flags & kFlagAccelLimited);
  EXPECT_EQ(g.counters().accel_clamps, 1u);
}

TEST(Safety, EStopLatchesUntilReleasedThenNeedsActivate) {
  SafetyGovernor g(SafetyConfig{}, kDt);
  SafetyInputs in;
  in.request = Transition::kActivate;
  in.command = 1.0;
  in.command_age = 0.0;
  g.step(in);
  in.request.reset();
  in.estop = true;
  in.dtheta = 2.0;
  auto o = g.step(in);
  EXPECT_EQ(o.state, Lifecycle::kEStop);
  EXPECT_DOUBLE_EQ(o.u, -20.0);
  in.dtheta = 0.0;
  o = g.step(in);
  EXPECT_FALSE(o.enable);
  in.request = Transition::kActivate;
  EXPECT_EQ(g.step(in).state, Lifecycle::kEStop);  // still engaged
  in.estop = false;
  in.request.reset();
  EXPECT_EQ(g.step(in).state, Lifecycle::kInactive);
  in.request = Transition::kActivate;
  EXPECT_EQ(g.step(in).state, Lifecycle::kActive);
  EXPECT_EQ(g.counters().estops, 1u);
}

TEST(Safety, LostTelemetryFaults) {
  SafetyGovernor g(SafetyConfig{}, kDt);
  SafetyInputs in;
  in.request = Transition::kActivate;
  g.step(in);
  in.request.reset();
  in.telemetry_age = 1.0;
  const auto o = g.step(in);
  EXPECT_EQ(o.state, Lifecycle::kFault);
  EXPECT_FALSE(o.enable);
  EXPECT_TRUE(o.flags & kFlagLinkLost);
}

TEST(Safety, BadConfigIsNamed) {
  SafetyConfig c;
  c.stop_decel = 60;
  c.stale_timeout = 0;
  const auto p = c.validate();
  ASSERT_EQ(p.size(), 2u);
  EXPECT_NE(p[0].find("stop_decel"), std::string::npos);
}

}  // namespace
}  // namespace rdip::bridge
