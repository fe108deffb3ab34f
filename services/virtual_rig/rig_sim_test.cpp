#include "core/constants.h"
#include "rig_sim.h"

#include <gtest/gtest.h>

#include <cmath>

namespace rdip::virtual_rig {
namespace {

rig::CommandPacket accel(double u, std::uint32_t seq, bool enable = true) {
  return {.seq = seq, .mode = rig::CommandMode::kAcceleration,
          .flags = static_cast<std::uint8_t>(enable ? rig::kCommandEnableMotor : 0),
          .value = static_cast<float>(u)};
}

TEST(RigSim, VelocityLoopTracksTheIntegratedAccelerationCommand) {
  RigSim s{RigOptions{}};
  for (int k = 0; k < 200; ++k) {
    s.receive(accel(10.0, k + 1));
    s.step(k);
  }
  EXPECT_NEAR(s.state().dtheta, 2.0, 0.05);  // 10 rad/s^2 for 0.2 s
  EXPECT_NEAR(s.state().theta, 0.2, 0.02);
}

TEST(RigSim, VelocityModeTracksTheSetPoint) {
  RigSim s{RigOptions{}};
  for (int k = 0; k < 200; ++k) {
    s.receive({.seq = static_cast<std::uint32_t>(k + 1), .mode = rig::CommandMode::kVelocity,
               .flags = rig::kCommandEnableMotor, .value = 3.0f});
    s.step(k);
  }
  EXPECT_NEAR(s.state().dtheta, 3.0, 1e-3);
}

TEST(RigSim, EncodersAreQuantisedAndZeroHangingDown) {
  RigSim s{RigOptions{}};
  s.receive(accel(0.0, 1));
  const auto t = s.step(0);
  EXPECT_EQ(t.counts_alpha, 0);
  EXPECT_EQ(t.counts_beta, 0);
  model::State x{0.0, -kPi + 0.01, 0.01, 0, 0, 0};
  s.set_state(x);
  const auto u = s.step(1);
  EXPECT_NEAR(u.counts_alpha, 0.01 * 8192 / kTwoPi, 1.01);
  EXPECT_NEAR(u.counts_beta, 0.01 * 4096 / kTwoPi, 1.01);
}

TEST(RigSim, LatencyDelaysTheCommand) {
  RigOptions o;
  o.latency_cycles = 5;
  RigSim s{o};
  s.receive(accel(50.0, 1));
  for (int k = 0; k < 5; ++k) EXPECT_EQ(s.step(k).applied, 0.0f) << k;
  EXPECT_GT(s.step(5).applied, 40.0f);
}

TEST(RigSim, SpeedProtectionTripsAndLatchesUntilDisabled) {
  RigOptions o;
  o.trip_speed = 5.0;
  RigSim s{o};
  std::uint32_t seq = 0;
  for (int k = 0; k < 300 && !s.tripped(); ++k) {
    s.receive(accel(50.0, ++seq));
    s.step(k);
  }
  ASSERT_TRUE(s.tripped());
  s.receive(accel(50.0, ++seq));
  EXPECT_TRUE(s.step(0).status & rig::kStatusSpeedTrip);
  s.receive(accel(0.0, ++seq, false));
  s.step(0);
  EXPECT_FALSE(s.tripped());
}

TEST(RigSim, CommandTimeoutDisablesTheMotor) {
  RigSim s{RigOptions{}};
  s.receive(accel(10.0, 1));
  rig::TelemetryPacket t;
  for (int k = 0; k < 150; ++k) t = s.step(k);
  EXPECT_TRUE(t.status & rig::kStatusCommandTimeout);
  EXPECT_FALSE(t.status & rig::kStatusMotorEnabled);
}

TEST(RigSim, BadOptionsAreNamed) {
  RigOptions o;
  o.latency_cycles = -1;
  o.encoders.counts_beta = 0;
  const auto p = o.validate();
  ASSERT_EQ(p.size(), 2u);
  EXPECT_NE(p[0].find("latency"), std::string::npos);
}

}  // namespace
}  // namespace rdip::virtual_rig
