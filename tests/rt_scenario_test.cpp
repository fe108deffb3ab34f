// The scenario runner's placement of a virtual rig (scenarios/README.md), with the real
// virtual_rig, hardware_bridge, controller and scenario_runner over UDP and Cyclone DDS on
// loopback, every process as its DDS-Security identity. Domain 79 (two topic prefixes), UDP
// ports 6296..6299.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <thread>

#include "rt_process.h"
#include "test_util/run_command.h"

namespace rdip::test {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

// The shipped EP1 hold-and-recover scenario (initial theta 0) on a rig whose arm rests at
// theta = 1 rad: the runner places the rig while the bridge is INACTIVE, so the arm's 1 rad
// jump is never a speed the governor sees while ACTIVE (placed while ACTIVE, it reads about
// 100 rad/s and trips), and it sends the target only once the rig is placed.
TEST(RtScenario, ARigRestingAwayFromTheInitialStateIsPlacedWithoutATrip) {
  use_loopback_cyclone();
  const std::string d = "79", prefix = "rt_scenario/79a";
  const std::string key = make_link_key("rt_scenario_a");
  Process rig(cat({RDIP_VIRTUAL_RIG, "--port", "6296", "--domain", d, "--topic-prefix", prefix, "--link-key", key,
                   "--x0", "1.0,-3.14159265,0,0,0,0"},
                  secure_as("rig")));
  std::this_thread::sleep_for(100ms);
  Process bridge(cat({RDIP_BRIDGE, "--rig-port", "6296", "--port", "6297", "--domain", d, "--topic-prefix", prefix,
                      "--no-realtime", "--link-key", key},
                     secure_as("bridge")));
  Process controller(cat({RDIP_CONTROLLER, "--mode", "lqr", "--domain", d, "--topic-prefix", prefix}, secure_as("controller")));
  const fs::path out = fs::temp_directory_path() / ("rt_scenario_placed_" + std::to_string(::getpid()));
  auto r = run_command(cat({RDIP_RUNNER, RDIP_SOURCE_DIR "/scenarios/lqr_hold_recover_ep1.yaml", "--domain", d,
                            "--topic-prefix", prefix, "--no-plot", "--out", out.string()},
                           secure_as("runner")));
  fs::remove_all(out);
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("PASS  bridge stays ACTIVE"), std::string::npos) << r.out;
  EXPECT_EQ(controller.stop(), 0) << controller.err();
  EXPECT_EQ(bridge.stop(), 0) << bridge.err();
  EXPECT_EQ(json_number(bridge.out(), "speed_trips"), 0) << bridge.out() << bridge.err();
  EXPECT_EQ(rig.stop(), 0);
}

// A rig that never takes the initial state (here: one that reads no disturbances) is an error
// before t = 0 that says so, not a run of checks against a rig somewhere else.
TEST(RtScenario, ARigThatIsNeverPlacedIsAnErrorNamingTheInitialState) {
  use_loopback_cyclone();
  const std::string d = "79", prefix = "rt_scenario/79b";
  const std::string key = make_link_key("rt_scenario_b");
  Process rig(cat({RDIP_VIRTUAL_RIG, "--port", "6298", "--no-dds", "--link-key", key}, secure_as("rig")));
  std::this_thread::sleep_for(100ms);
  Process bridge(cat({RDIP_BRIDGE, "--rig-port", "6298", "--port", "6299", "--domain", d, "--topic-prefix", prefix,
                      "--no-realtime", "--link-key", key},
                     secure_as("bridge")));
  const fs::path out = fs::temp_directory_path() / ("rt_scenario_unplaced_" + std::to_string(::getpid()));
  auto r = run_command(cat({RDIP_RUNNER, RDIP_SOURCE_DIR "/scenarios/lqr_hold_recover_ep1.yaml", "--domain", d,
                            "--topic-prefix", prefix, "--no-plot", "--out", out.string()},
                           secure_as("runner")));
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  EXPECT_NE(r.err.find("the rig did not take the scenario's initial state within 2.0 s"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("rt_scenario/79b/disturbance"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out / "report.json"));
  fs::remove_all(out);
  EXPECT_EQ(bridge.stop(), 0) << bridge.err();
  EXPECT_EQ(rig.stop(), 0);
}

}  // namespace
}  // namespace rdip::test
