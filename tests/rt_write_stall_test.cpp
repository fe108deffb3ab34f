// The bridge's loop never waits on a DDS write (docs/realtime.md, "Writes never block the loop"),
// with the real processes: virtual_rig and hardware_bridge joined as their identities, a
// subscriber of State and BridgeStats that never takes and is then stopped (SIGSTOP: it
// acknowledges nothing; tests/rt_stalled_reader.cpp), and secured late joiners coming and going
// while the loop runs. The exit JSON counts the loop's writes: refused, slow, the longest.
// Domains 195..196; UDP ports 7210..7221.
#include <gtest/gtest.h>

#include <csignal>
#include <chrono>
#include <optional>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "cyclone/rt_topics.h"
#include "rt_process.h"
#include "security/files.h"
#include "test_util/run_command.h"

namespace rdip::test {
namespace {

using namespace std::chrono_literals;

// A secured rig and bridge (not real-time: a test machine), and the argv of a stalled reader.
class SecureRig {
 public:
  SecureRig(int domain, int port, const std::vector<std::string>& bridge_args = {})
      : domain_(std::to_string(domain)), prefix_("rt_write_stall/" + domain_) {
    use_loopback_cyclone();
    const std::string key = make_link_key("rt_write_stall_" + domain_);
    rig_.emplace(cat({RDIP_VIRTUAL_RIG, "--port", std::to_string(port), "--domain", domain_, "--topic-prefix", prefix_,
                      "--link-key", key},
                     secure_as("rig")));
    std::this_thread::sleep_for(100ms);
    bridge_.emplace(cat(cat({RDIP_BRIDGE, "--rig-port", std::to_string(port), "--port", std::to_string(port + 1),
                             "--domain", domain_, "--topic-prefix", prefix_, "--no-realtime",
                             // a loaded test machine may stall the rig for tens of ms
                             "--link-timeout-ms", "500", "--link-key", key},
                            secure_as("bridge")),
                        bridge_args));
  }
  ~SecureRig() {
    if (bridge_) bridge_->stop();
    if (rig_) rig_->stop();
  }
  std::vector<std::string> reader(double seconds) const {
    return cat({RDIP_STALLED_READER, "--domain", domain_, "--topic-prefix", prefix_, "--seconds", std::to_string(seconds)},
               secure_as("observer"));
  }
  // Stops the bridge; its exit JSON.
  std::string stop_bridge() {
    EXPECT_EQ(bridge_->stop(), 0) << bridge_->err();
    return bridge_->out();
  }
  const std::string& prefix() const { return prefix_; }

 private:
  std::string domain_, prefix_;
  std::optional<Process> rig_, bridge_;
};

bool matched(Process& p, std::chrono::milliseconds limit) {
  return eventually([&] { return p.out().find("matched") != std::string::npos; }, limit, 20ms);
}

// A reliable writer that waits for a full history blocks the loop for up to Cyclone's default
// 100 ms (the ~100 ms stalls of the secured runs in docs/benchmarks.md were suspected to be
// this); a best-effort one or one with max_blocking_time 0 never does. Here every reader of the
// bridge is as slow as one can be, and new secured readers keep joining (each a handshake and a
// key exchange with the bridge) while the loop writes.
TEST(RtWriteStall, AStalledReaderAndSecuredLateJoinersNeverMakeTheLoopWaitOnAWrite) {
  SecureRig r(195, 7210);
  Process stalled(r.reader(30));
  // Secured discovery (a handshake and a key exchange) took over 8 s once under ctest -j2 beside
  // the plane's tests (the test ended at 10.1 s); 20 s bounds it without hiding a stall.
  ASSERT_TRUE(matched(stalled, 20000ms)) << stalled.err();
  ASSERT_TRUE(stalled.signal(SIGSTOP));
  for (int i = 0; i < 3; ++i) {  // late joiners: each joins, matches the bridge's writers, leaves
    Process late(r.reader(0.5));
    EXPECT_TRUE(matched(late, 20000ms)) << late.err();
    EXPECT_EQ(late.wait(10), 0) << late.err();
  }
  std::this_thread::sleep_for(500ms);
  const std::string json = r.stop_bridge();
  stalled.signal(SIGCONT);
  stalled.stop();
  const double loops = json_number(json, "loops");
  ASSERT_GT(loops, 1000) << json;
  // The counters are in the summary (absent before: the writes' results were ignored).
  for (const char* k : {"state_write_failed", "state_write_slow", "state_write_max_us", "stats_write_failed",
                        "stats_write_slow", "stats_write_max_us"})
    EXPECT_GE(json_number(json, k), 0) << k << " missing: " << json;
  // State is best effort: Cyclone never refuses it. A slow write is possible on a loaded machine
  // (counted), but none waits anything like max_blocking_time's 100 ms.
  EXPECT_EQ(json_number(json, "state_write_failed"), 0) << json;
  EXPECT_LE(json_number(json, "state_write_slow"), loops) << json;
  EXPECT_LT(json_number(json, "state_write_max_us"), 50'000) << json;
  EXPECT_LT(json_number(json, "stats_write_max_us"), 50'000) << json;
  EXPECT_LT(json_number(json, "period_max_us"), 500'000) << json;  // never the link-loss timeout
  EXPECT_EQ(json_number(json, "link_losses"), 0) << json;
}

// Every write over --slow-write-us is counted, in the exit JSON and in the published BridgeStats.
TEST(RtWriteStall, SlowWritesAreCountedInTheSummaryAndTheStats) {
  SecureRig r(196, 7220, {"--slow-write-us", "0"});  // every write takes more than 0 us
  auto p = cyclone::Participant::create(196, security::SecurityFiles::in_folder(rt_security_dir(), "observer"));
  ASSERT_TRUE(p) << p.message();
  auto t = cyclone::Topic::create(*p, &rdip_rt_BridgeStats_desc, cyclone::RtTopicNames{r.prefix()}.stats());
  ASSERT_TRUE(t) << t.message();
  auto stats = cyclone::Reader<rdip_rt_BridgeStats>::create(*p, *t, cyclone::qos::stats());
  ASSERT_TRUE(stats) << stats.message();
  rdip_rt_BridgeStats s{};
  EXPECT_TRUE(eventually([&] { return stats->take_latest(s) > 0 && s.state_write_slow > 100; }, 8000ms))
      << "BridgeStats: " << s.loops << " loops, " << s.state_write_slow << " slow State writes";
  EXPECT_GE(s.state_write_slow, s.loops);
  std::this_thread::sleep_for(1000ms);
  const std::string json = r.stop_bridge();
  const double loops = json_number(json, "loops");
  ASSERT_GT(loops, 500) << json;
  EXPECT_GE(json_number(json, "state_write_slow"), loops) << json;  // at least one State per loop
  EXPECT_GE(json_number(json, "stats_write_slow"), loops / 100) << json;  // every 100 loops
  EXPECT_GT(json_number(json, "state_write_max_us"), 0) << json;
  EXPECT_EQ(json_number(json, "state_write_failed"), 0) << json;
}

TEST(RtWriteStall, ABadSlowWriteBoundIsRefusedWithOneLine) {
  use_loopback_cyclone();
  auto res = run_command(cat({RDIP_BRIDGE, "--slow-write-us", "-5", "--domain", "196", "--insecure-link"}, secure_as("bridge")));
  EXPECT_EQ(res.exit_code, 2) << res.err;
  EXPECT_NE(res.err.find("--slow-write-us: must be in [0, 1000000], got -5"), std::string::npos) << res.err;
}

}  // namespace
}  // namespace rdip::test
