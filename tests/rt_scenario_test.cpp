// Scenarios through the whole real-time chain, with the real processes: scenario_runner ->
// controller -> hardware_bridge -> virtual_rig over UDP and Cyclone DDS on loopback, every process
// as its DDS-Security identity: the shipped hold-and-recover scenarios with the LQR and with a
// policy that hands over to it, and the runner's placement of a virtual rig
// (scenarios/README.md). Domains 75, 78 and 79 (two topic prefixes); UDP ports 6250-6251,
// 6280-6291 and 6294-6299.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <thread>
#include <utility>

#include "policy/policy.h"
#include "rt_process.h"
#include "test_util/run_command.h"

namespace rdip::test {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

// The whole chain over DDS and UDP: scenario_runner -> controller (LQR) -> hardware_bridge ->
// virtual_rig, on the shipped EP3 hold-and-recover scenario.
TEST(RtEndToEnd, LqrHoldAndRecoverScenarioPasses) {
  use_loopback_cyclone();
  const std::string d = "75", prefix = "rt_test/75";
  SecuredRigLink link("rt_test_" + d, d, prefix, 6250);
  Process& rig = link.rig;
  Process& bridge = link.bridge;
  Process controller(cat({RDIP_CONTROLLER, "--mode", "lqr", "--domain", d, "--topic-prefix", prefix}, secure_as("controller")));
  const auto out = std::filesystem::temp_directory_path() / "rt_e2e_ep3";
  std::filesystem::remove_all(out);
  auto r = run_command(cat({RDIP_RUNNER, RDIP_SOURCE_DIR "/scenarios/lqr_hold_recover_ep3.yaml", "--domain", d,
                           "--topic-prefix", prefix, "--out", out.string()},
                          secure_as("runner")));
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("PASS  recovers EP3 after the impulse"), std::string::npos) << r.out;
  EXPECT_TRUE(std::filesystem::exists(out / "report.json"));
  EXPECT_GT(std::filesystem::file_size(out / "run.csv"), 10000u);
  EXPECT_TRUE(std::filesystem::exists(out / "plot.png"));
  EXPECT_EQ(controller.stop(), 0);
  EXPECT_EQ(bridge.stop(), 0);
  const std::string json = bridge.out();
  EXPECT_EQ(json_number(json, "speed_trips"), 0) << json << bridge.err() << rig.err();
  EXPECT_GT(json_number(json, "latency_samples"), 400) << json;
  EXPECT_EQ(rig.stop(), 0);
  std::filesystem::remove_all(out);
}

// Policy mode hands over to the LQR inside the catch region (services/controller): with a
// policy that does nothing, the EP2 scenario passes only because the fallback takes over; with
// --no-fallback the same scenario fails.
TEST(RtEndToEnd, PolicyModeFallsBackToTheLqrInsideTheCatchRegion) {
  use_loopback_cyclone();
  const std::string path = (std::filesystem::temp_directory_path() / "rt_zero_policy.rdpol").string();
  ASSERT_TRUE(policy::Policy::zero(10, 1).save(path).ok());
  const std::string d = "78", prefix = "rt_test/78";
  auto run = [&](bool fallback, int port) {
    SecuredRigLink link("rt_test_" + d, d, prefix, port);
    std::vector<std::string> c =
        cat({RDIP_CONTROLLER, "--mode", "policy", "--policy", path, "--domain", d, "--topic-prefix", prefix}, secure_as("controller"));
    if (!fallback) c.push_back("--no-fallback");
    Process controller(c);
    const auto out = std::filesystem::temp_directory_path() / ("rt_fallback_" + std::to_string(port));
    auto r = run_command(cat({RDIP_RUNNER, RDIP_SOURCE_DIR "/scenarios/lqr_hold_recover_ep2.yaml", "--domain", d,
                             "--topic-prefix", prefix, "--no-plot", "--out", out.string()},
                            secure_as("runner")));
    std::filesystem::remove_all(out);
    EXPECT_EQ(controller.stop(), 0);
    EXPECT_EQ(link.bridge.stop(), 0);
    EXPECT_EQ(link.rig.stop(), 0);
    return std::pair{r, controller.err()};
  };
  auto [with, with_log] = run(true, 6280);
  EXPECT_EQ(with.exit_code, 0) << with.out << with.err;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(with_log, m, std::regex("(\\d+) mode switches"))) << with_log;
  EXPECT_GE(std::stoi(m[1]), 1) << with_log;
  auto [without, without_log] = run(false, 6290);
  EXPECT_NE(without.exit_code, 0) << without.out;
  EXPECT_NE(without.out.find("FAIL"), std::string::npos) << without.out;
  EXPECT_NE(without_log.find(" 0 mode switches"), std::string::npos) << without_log;
  std::filesystem::remove(path);
}

// The shipped EP1 hold-and-recover scenario (initial theta 0) on a rig whose arm rests at
// theta = 1 rad: the runner places the rig while the bridge is INACTIVE, so the arm's 1 rad
// jump is never a speed the governor sees while ACTIVE (placed while ACTIVE, it reads about
// 100 rad/s and trips), and it sends the target only once the rig is placed.
TEST(RtScenario, ARigRestingAwayFromTheInitialStateIsPlacedWithoutATrip) {
  use_loopback_cyclone();
  const std::string d = "79", prefix = "rt_scenario/79a";
  SecuredRigLink link("rt_scenario_a", d, prefix, 6296, {"--x0", "1.0,-3.14159265,0,0,0,0"}, {"--no-realtime"});
  Process& rig = link.rig;
  Process& bridge = link.bridge;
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

// An initial state with rates: the rig holds its angles still before it lets go with those
// rates, so the runner waits for the placed angles and a still arm (not for the rates), and the
// run is made (here the arm released at 2 rad/s beside EP0, which the LQR brings back).
TEST(RtScenario, AnInitialStateWithRatesIsPlacedAndRun) {
  use_loopback_cyclone();
  const std::string d = "79", prefix = "rt_scenario/79c";
  const fs::path yaml = fs::temp_directory_path() / ("rt_scenario_rates_" + std::to_string(::getpid()) + ".yaml");
  {
    std::ofstream f(yaml);
    f << "name: moving_start\nduration: 2.0\ninitial_state: [0.0, -3.14159265, 0.0, 2.0, 0.0, 0.0]\n"
         "events:\n  - {at: 0.0, target: 0}\nchecks:\n"
         "  - {name: back at EP0, kind: reach, target: 0, from: 0.0, within: 2.0, hold: 0.5, tolerance: 0.3}\n";
  }
  SecuredRigLink link("rt_scenario_c", d, prefix, 6294, {}, {"--no-realtime"});
  Process& rig = link.rig;
  Process& bridge = link.bridge;
  Process controller(cat({RDIP_CONTROLLER, "--mode", "lqr", "--domain", d, "--topic-prefix", prefix}, secure_as("controller")));
  const fs::path out = fs::temp_directory_path() / ("rt_scenario_rates_" + std::to_string(::getpid()));
  auto r = run_command(cat({RDIP_RUNNER, yaml.string(), "--domain", d, "--topic-prefix", prefix, "--no-plot", "--out",
                            out.string()},
                           secure_as("runner")));
  EXPECT_NE(r.exit_code, 3) << r.out << r.err;  // the run was made (its checks are the LQR's business)
  EXPECT_EQ(r.err.find("did not take the scenario's initial state"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(out / "report.json")) << r.out << r.err;
  fs::remove_all(out);
  fs::remove(yaml);
  EXPECT_EQ(controller.stop(), 0) << controller.err();
  EXPECT_EQ(bridge.stop(), 0) << bridge.err();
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
