// The hardware bridge's service without its main() (hardware_bridge.h): create() refusing a bad
// config (before any socket or DDS entity) and the summary's exit line.
#include "hardware_bridge.h"

#include <gtest/gtest.h>

namespace rdip::bridge {
namespace {

TEST(HardwareBridgeService, CreateRefusesABadConfigNamingTheField) {
  Config c;
  c.rate_window = 0;
  auto b = HardwareBridge::create(c);
  ASSERT_FALSE(b);
  EXPECT_NE(b.message().find("rate_window"), std::string::npos) << b.message();
  c = Config{};
  c.cpu = -5;
  EXPECT_NE(join_problems(c.validate()).find("cpu"), std::string::npos);
}

TEST(HardwareBridgeService, TheExitLineKeepsItsMembersInOrderInMicroseconds) {
  Summary s;
  s.stats.loops = 1000;
  s.stats.period_p50_ns = 1'000'049;  // 1000.049 us -> 1000.0
  s.stats.realtime = true;
  s.controller_max_ns = 123'456;
  s.last_trip_dtheta = 12.34567;
  s.lifecycle = "ACTIVE";
  s.stats.state_write_slow = 3;
  s.stats.state_write_max_ns = 1'234'567;
  s.observer = {.samples = 3000, .fast = 1000, .by_angle = 7, .by_arm = 993};
  const std::string line = json_text(summary_json(s));
  EXPECT_EQ(line.find("{\"loops\": 1000, \"overruns\": 0,"), 0u) << line;
  EXPECT_NE(line.find("\"period_p50_us\": 1000.0,"), std::string::npos) << line;
  EXPECT_NE(line.find("\"controller_max_us\": 123.5,"), std::string::npos) << line;
  EXPECT_NE(line.find("\"last_trip_dtheta\": 12.346, \"realtime\": true, \"lifecycle\": \"ACTIVE\", "), std::string::npos)
      << line;
  // The loop's writes, after every member the line had before them.
  EXPECT_NE(line.find("\"state_write_failed\": 0, \"state_write_slow\": 3, \"state_write_max_us\": 1234.6, "
                      "\"stats_write_failed\": 0, \"stats_write_slow\": 0, \"stats_write_max_us\": 0.0, "),
            std::string::npos)
      << line;
  // The observer's modes last (quiet holds, issue 26): a share, not a count, for how often fast.
  EXPECT_NE(line.find("\"observer_samples\": 3000, \"observer_fast_share\": 0.3333, "
                      "\"observer_fast_by_angle\": 7, \"observer_fast_by_arm\": 993}"),
            std::string::npos)
      << line;
  EXPECT_EQ(line.find('\n'), std::string::npos);  // one line
}

}  // namespace
}  // namespace rdip::bridge
