// The virtual rig's service without its main() (virtual_rig.h): its config, create() and run().
// No DDS (Config::dds = false); UDP on the loopback only.
#include "virtual_rig.h"

#include <gtest/gtest.h>

#include "core/result.h"
#include "rig_protocol/udp.h"

namespace rdip::virtual_rig {
namespace {

Config quiet() {
  Config c;
  c.dds = false;
  c.insecure_link = true;
  c.port = 0;  // set by each test
  return c;
}

TEST(VirtualRigService, DefaultsAreValidAndABadFieldIsNamed) {
  EXPECT_TRUE(Config{}.validate().empty()) << join_problems(Config{}.validate());
  Config c;
  c.port = 70000;
  ASSERT_EQ(c.validate().size(), 1u);
  EXPECT_NE(c.validate()[0].find("port"), std::string::npos);
  c = Config{};
  c.cpu = -2;
  EXPECT_NE(join_problems(c.validate()).find("cpu"), std::string::npos);
}

TEST(VirtualRigService, CreateRefusesAPortAlreadyBound) {
  auto taken = rig::UdpSocket::bind("127.0.0.1", 0);
  ASSERT_TRUE(taken) << taken.message();
  Config c = quiet();
  c.port = taken->port();
  auto rig = VirtualRig::create(c);
  EXPECT_FALSE(rig);
}

TEST(VirtualRigService, RunsForItsDurationAndReturnsItsSummary) {
  auto probe = rig::UdpSocket::bind("127.0.0.1", 0);  // a free port, released at once
  ASSERT_TRUE(probe) << probe.message();
  Config c = quiet();
  c.port = probe->port();
  probe = rig::UdpSocket::bind("127.0.0.1", 0);  // drops the first
  c.duration = 0.05;
  auto rig = VirtualRig::create(c);
  ASSERT_TRUE(rig) << rig.message();
  auto s = (*rig)->run();
  ASSERT_TRUE(s) << s.message();
  EXPECT_EQ(s->link.packets, 0u);  // nobody sent a command
  EXPECT_FALSE(s->authenticated);
}

TEST(VirtualRigService, StopEndsTheRunBeforeItsFirstCycle) {
  auto probe = rig::UdpSocket::bind("127.0.0.1", 0);
  ASSERT_TRUE(probe) << probe.message();
  Config c = quiet();
  c.port = probe->port();
  probe = rig::UdpSocket::bind("127.0.0.1", 0);
  auto rig = VirtualRig::create(c);  // duration 0: until stopped
  ASSERT_TRUE(rig) << rig.message();
  (*rig)->stop();
  auto s = (*rig)->run();
  ASSERT_TRUE(s) << s.message();
  EXPECT_EQ(s->overruns, 0u);
}

}  // namespace
}  // namespace rdip::virtual_rig
