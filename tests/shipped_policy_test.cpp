// The shipped policy (policies/, issue 7): its ONNX export gives its actions; it passes a reduced
// transition matrix as the deployed controller (the policy with the LQR catching near the target)
// and alone (policies/README.md); and the paper's 60 s sequence passes end to end through the
// real processes (scenario_runner -> controller -> hardware_bridge -> virtual_rig over UDP), as
// the README's main job runs it, and with the controller's --no-fallback (the policy alone).
// Domains 84 and 85, UDP ports 6340/6341 and 6342/6343.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <regex>
#include <sstream>
#include <thread>

#include "core/constants.h"
#include "core/rng.h"
#include "policy/onnx.h"
#include "policy/policy.h"
#include "rt_process.h"
#include "test_util/run_command.h"

namespace rdip::test {
namespace {

using namespace std::chrono_literals;

const std::string kPolicy = RDIP_SOURCE_DIR "/policies/rdip.rdpol";
const std::string kOnnx = RDIP_SOURCE_DIR "/policies/rdip.onnx";

// The 16 cells of `rdip evaluate`'s printout, rows from EP0..EP3, columns to EP0..EP3.
std::vector<double> cells(const std::string& out) {
  std::vector<double> c;
  const std::regex row("EP[0-3] [a-z-]+ +([0-9.]+) +([0-9.]+) +([0-9.]+) +([0-9.]+)");
  for (std::sregex_iterator it(out.begin(), out.end(), row), end; it != end; ++it)
    for (int k = 1; k <= 4; ++k) c.push_back(std::stod((*it)[k]));
  return c;
}

TEST(ShippedPolicy, OnnxGraphGivesThePolicysActions) {
  auto policy = policy::Policy::load(kPolicy);
  ASSERT_TRUE(policy) << policy.message();
  auto onnx = policy::OnnxPolicy::load(kOnnx);
  ASSERT_TRUE(onnx) << onnx.message();
  ASSERT_EQ(onnx->obs_size(), policy->obs_size());
  EXPECT_EQ(onnx->metadata().at("ep_encoding"), "onehot");
  // Observations as the controller builds them: sin/cos of angles, scaled rates, one-hot EP.
  const int n = 2000, d = policy->obs_size();
  Rng r(11);
  std::vector<float> x(static_cast<std::size_t>(n * d), 0.0f), want(n), got(n);
  for (int k = 0; k < n; ++k) {
    float* o = x.data() + k * d;
    for (int j = 0; j < 3; ++j) {
      const double a = r.uniform(-kPi, kPi);
      o[2 * j] = static_cast<float>(std::sin(a)), o[2 * j + 1] = static_cast<float>(std::cos(a));
    }
    for (int j = 6; j < 9; ++j) o[j] = static_cast<float>(r.uniform(-2, 2));
    o[9 + r.below(4)] = 1.0f;
  }
  policy->act(x.data(), n, want.data());
  onnx->act(x.data(), n, got.data());
  double worst = 0, spread = 0;
  for (int k = 0; k < n; ++k)
    worst = std::max(worst, static_cast<double>(std::abs(want[k] - got[k]))),
    spread = std::max(spread, static_cast<double>(std::abs(want[k])));
  EXPECT_LT(worst, 1e-5);
  EXPECT_GT(spread, 0.5);  // a trained policy acts: the comparison means something
}

// 5 trials per cell (the full report, policies/report/, has 20). The report's figures with the
// margin 5 trials need (the GEMM kernel is chosen per CPU, so another machine's trials may part
// from these): deployed and alone, 1.00 in every cell on six of seven seeds and 0.95 at worst on
// the seventh -> here >= 0.8 (1.00 here), mean reward 800-838 over 100 episodes -> >= 750 over 20
// (827 deployed, 834 alone here).
TEST(ShippedPolicy, PassesTheReducedMatrix) {
  const auto deployed = run_command({RDIP_BIN, "evaluate", kPolicy, "--trials", "5", "--reward-episodes", "20",
                                     "--lqr-catch", "--min-success", "0.8", "--min-reward", "750"});
  EXPECT_EQ(deployed.exit_code, 0) << deployed.out << deployed.err;
  const auto alone = run_command({RDIP_BIN, "evaluate", kPolicy, "--trials", "5", "--reward-episodes", "20",
                                  "--min-success", "0.8", "--min-reward", "750"});
  EXPECT_EQ(alone.exit_code, 0) << alone.out << alone.err;
  const auto c = cells(alone.out);
  ASSERT_EQ(c.size(), 16u) << alone.out;
  for (int i = 0; i < 16; ++i) EXPECT_GE(c[i], 0.8) << "EP" << i / 4 << " -> EP" << i % 4 << "\n" << alone.out;
}

// The paper's sequence through the real processes, the controller given `extra` options. With
// quiet false only the holds' quiet checks may fail (the policy alone at EP3 is not quiet).
void paper_sequence(const std::string& d, int port, const std::vector<std::string>& extra, bool quiet = true) {
  use_loopback_cyclone();
  const std::string prefix = "rt_test/" + d;
  const auto as = [](std::vector<std::string> argv, const std::string& role) {
    for (auto& a : secure_as(role)) argv.push_back(a);
    return argv;
  };
  const std::string key = make_link_key("shipped_policy_" + d);
  Process rig(as({RDIP_VIRTUAL_RIG, "--port", std::to_string(port), "--domain", d, "--topic-prefix", prefix, "--link-key", key},
                 "rig"));
  std::this_thread::sleep_for(100ms);
  Process bridge(as({RDIP_BRIDGE, "--rig-port", std::to_string(port), "--port", std::to_string(port + 1), "--domain", d,
                     "--topic-prefix", prefix, "--link-timeout-ms", "500", "--link-key", key},
                    "bridge"));
  std::vector<std::string> controller_args = as({RDIP_CONTROLLER, "--mode", "policy", "--policy", kPolicy, "--domain", d,
                                                 "--topic-prefix", prefix},
                                                "controller");
  controller_args.insert(controller_args.end(), extra.begin(), extra.end());
  Process controller(controller_args);
  const auto out = std::filesystem::temp_directory_path() / ("rdip_shipped_paper_sequence_" + d);
  const auto r = run_command(as({RDIP_RUNNER, RDIP_SOURCE_DIR "/scenarios/paper_sequence_60s.yaml", "--domain", d,
                                 "--topic-prefix", prefix, "--no-plot", "--out", out.string()},
                                "runner"));
  if (quiet) {
    EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
    EXPECT_NE(r.out.find("PASS  EP3 quiet after the impulse"), std::string::npos) << r.out;
  } else {
    std::istringstream lines(r.out);
    for (std::string line; std::getline(lines, line);)
      if (line.rfind("FAIL  ", 0) == 0) {
        EXPECT_NE(line.find(" quiet"), std::string::npos) << line << "\n" << r.out;
      }
    EXPECT_NE(r.out.find("PASS  back to EP0"), std::string::npos) << r.out << r.err;
  }
  EXPECT_NE(r.out.find("PASS  reaches EP3"), std::string::npos) << r.out;
  EXPECT_TRUE(std::filesystem::exists(out / "report.json"));
  std::filesystem::remove_all(out);
  EXPECT_EQ(controller.stop(), 0);
  EXPECT_EQ(bridge.stop(), 0);
  // On a failure, the bridge's exit line (its observer's share of samples fast, and what set it fast).
  if (testing::Test::HasFailure()) std::printf("bridge exit: %s\n", bridge.out().c_str());
  EXPECT_EQ(rig.stop(), 0);
}

TEST(ShippedPolicy, PaperSequencePassesThroughTheRealProcesses) { paper_sequence("84", 6340, {}); }

// Every transition and recovery; the holds' quiet checks are the catch's (at EP3 the policy's own
// u std was 1.5 and 5.6 rad/s^2, 2026-12-24).
TEST(ShippedPolicy, PaperSequencePassesWithThePolicyAlone) { paper_sequence("85", 6342, {"--no-fallback"}, false); }

// Planning at run time in the controller (32 samples: ~4 ms a plan on this machine class,
// docs/benchmarks.md), with the deployed controller's catch.
TEST(ShippedPolicy, PaperSequencePassesWithPlanningAtRunTime) {
  paper_sequence("86", 6344, {"--plan", "--plan-samples", "32", "--plan-latency-ms", "5"});
}

}  // namespace
}  // namespace rdip::test
