// `rdip evaluate` end to end: the real binary on an exported policy, its report files, the bar
// check's exit status, and bad input.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "policy/policy.h"
#include "test_util/refused.h"
#include "test_util/run_command.h"

namespace rdip {
namespace {

namespace fs = std::filesystem;
using test::read_file;
using test::run_command;
using test::split_lines;
using Json = nlohmann::json;

// The report of an evaluation in `dir`, parsed.
Json report_in(const std::string& dir) { return Json::parse(read_file(fs::path(dir) / "report.json")); }

// A policy whose action is always 0.
std::string zero_policy(const std::string& name) {
  const std::string path = testing::TempDir() + name;
  EXPECT_TRUE(policy::Policy::zero(10, 1).save(path).ok());
  return path;
}

TEST(EvaluateCli, WritesTheReportAndChecksTheBar) {
  const std::string policy = zero_policy("evaluate_cli_zero.rdpol");
  const std::string dir = testing::TempDir() + "evaluate_cli_out";
  fs::remove_all(dir);
  const auto r = run_command({RDIP_BIN, "evaluate", policy, "--trials", "2", "--reward-episodes", "4", "--out-dir", dir});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("worst transition 0.00"), std::string::npos) << r.out;
  std::ifstream json(fs::path(dir) / "report.json");
  const std::string text((std::istreambuf_iterator<char>(json)), {});
  EXPECT_NE(text.find("\"matrix\""), std::string::npos);
  EXPECT_NE(text.find("\"mean_reward\""), std::string::npos);
  EXPECT_NE(text.find("\"reward_form\": \"corrected\""), std::string::npos);
  EXPECT_NE(text.find("\"reward_breakdown\""), std::string::npos);
  EXPECT_NE(r.out.find("per-step reward by second:"), std::string::npos) << r.out;
  // The printed Eq. (16) (no R_beta, no R_theta', R_beta' twice) on request, named as such.
  const auto printed = run_command({RDIP_BIN, "evaluate", policy, "--trials", "1", "--reward-episodes", "4", "--reward", "printed"});
  ASSERT_EQ(printed.exit_code, 0) << printed.err;
  EXPECT_NE(printed.out.find("Eq. (16) as printed"), std::string::npos) << printed.out;
  EXPECT_TRUE(fs::exists(fs::path(dir) / "matrix.csv"));
  EXPECT_TRUE(fs::exists(fs::path(dir) / "heatmap.png"));
  const auto bar = run_command({RDIP_BIN, "evaluate", policy, "--trials", "2", "--reward-episodes", "4", "--min-success", "0.95"});
  EXPECT_EQ(bar.exit_code, 4);
  EXPECT_NE(bar.err.find("below the bar"), std::string::npos) << bar.err;
}

// matrix.csv's rows are "from to rate" as its header says, the cells of report.json's matrix
// (rows: the start). The shipped policy under an arm-speed limit of 8 rad/s falls from EP3 to EP0
// but cannot swing up from EP0 to EP3 (measured), so rows with the two swapped fail here.
TEST(EvaluateCli, TheMatrixCsvRowsAreFromThenTo) {
  const std::string dir = testing::TempDir() + "evaluate_cli_rows";
  fs::remove_all(dir);
  const auto r = run_command({RDIP_BIN, "evaluate", RDIP_SOURCE_DIR "/policies/rdip.rdpol", "--max-arm-speed", "8",
                              "--trials", "2", "--reward-episodes", "2", "--out-dir", dir});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Json m = report_in(dir)["matrix"];
  ASSERT_EQ(m.size(), 4u);
  const auto lines = split_lines(read_file(fs::path(dir) / "matrix.csv"));
  ASSERT_EQ(lines.size(), 17u);
  EXPECT_EQ(lines[0], "# from to success_rate");
  int asymmetric = 0;
  for (std::size_t k = 1; k < lines.size(); ++k) {
    std::istringstream row(lines[k]);
    int from = -1, to = -1;
    double rate = -1;
    ASSERT_TRUE(row >> from >> to >> rate) << lines[k];
    EXPECT_NEAR(rate, m[from][to].get<double>(), 1e-6) << lines[k];
    asymmetric += m[from][to].get<double>() != m[to][from].get<double>();
  }
  EXPECT_GT(asymmetric, 0) << "a symmetric matrix cannot tell the columns apart";
}

// --robustness: the matrix and recovery under each condition in report.json, a heat map per
// condition, a summary table; --min-success looks at the main matrix, --min-robust-success at
// every condition's.
TEST(EvaluateCli, WritesTheRobustnessSectionAndAHeatMapPerCondition) {
  const std::string policy = zero_policy("evaluate_cli_robust.rdpol");
  const std::string dir = testing::TempDir() + "evaluate_cli_robust";
  fs::remove_all(dir);
  const std::vector<std::string> base{RDIP_BIN, "evaluate", policy, "--trials", "1", "--reward-episodes", "2", "--robustness"};
  auto args = base;
  args.insert(args.end(), {"--out-dir", dir, "--min-success", "0", "--min-robust-success", "0"});
  const auto r = run_command(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string json = read_file(fs::path(dir) / "report.json");
  EXPECT_NE(json.find("\"robustness\""), std::string::npos) << json;
  for (const char* name : {"nominal", "params10", "encoders", "latency1ms", "latency2ms", "combined"}) {
    EXPECT_NE(json.find(std::string("\"name\": \"") + name + "\""), std::string::npos) << name;
    EXPECT_TRUE(fs::exists(fs::path(dir) / ("heatmap_" + std::string(name) + ".png"))) << name;
    EXPECT_TRUE(fs::exists(fs::path(dir) / ("matrix_" + std::string(name) + ".csv"))) << name;
  }
  EXPECT_TRUE(fs::exists(fs::path(dir) / "heatmap.png"));
  for (const char* row : {"robustness (1 trials", "nominal  ", "params +-10 %", "latency 2 ms", "combined (+-10 %, encoders, 2 ms)"})
    EXPECT_NE(r.out.find(row), std::string::npos) << row << "\n" << r.out;
  // The zero policy holds EP0 only: every condition is below 0.5, the main bar of 0 is met.
  args = base;
  args.insert(args.end(), {"--min-success", "0", "--min-robust-success", "0.5"});
  const auto bar = run_command(args);
  EXPECT_EQ(bar.exit_code, 4);
  EXPECT_NE(bar.err.find("--min-robust-success (nominal 0)"), std::string::npos) << bar.err;
  EXPECT_NE(bar.err.find("combined 0"), std::string::npos) << bar.err;
  EXPECT_EQ(bar.err.find("--min-success"), std::string::npos) << bar.err;
  // A later run into the folder without --robustness leaves no condition's file of this one.
  const auto again = run_command({RDIP_BIN, "evaluate", policy, "--trials", "1", "--reward-episodes", "2", "--out-dir", dir});
  ASSERT_EQ(again.exit_code, 0) << again.err;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    EXPECT_TRUE(n.rfind("matrix_", 0) != 0 && n.rfind("heatmap_", 0) != 0) << n;
  }
  EXPECT_TRUE(fs::exists(fs::path(dir) / "matrix.csv"));
}

// The deployed-path options on the main evaluation, printed and in report.json.
TEST(EvaluateCli, DeployedPathOptionsApplyToTheMainEvaluation) {
  const std::string policy = zero_policy("evaluate_cli_path.rdpol");
  const std::string dir = testing::TempDir() + "evaluate_cli_path";
  fs::remove_all(dir);
  const auto r = run_command({RDIP_BIN, "evaluate", policy, "--trials", "1", "--reward-episodes", "2", "--encoders",
                              "--latency-ms", "2", "--param-spread", "0.1", "--out-dir", dir});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // The rates by the bridge's default estimate, the observer.
  EXPECT_NE(r.out.find("deployed path: encoders 20000/8192/4096 counts (rates by the observer, 200 rad/s), latency 2 "
                       "ms, parameter spread +-10 %"),
            std::string::npos) << r.out;
  EXPECT_EQ(report_in(dir)["deployed_path"],
            Json::parse(R"({"encoder_counts": [20000, 8192, 4096], "rate_window": 10, "latency_ms": 2, "param_spread": 0.1,
                            "rates": "observer", "observer_bandwidth": 200, "observer_rest_bandwidth": 50,
                            "observer_dead_zone": 0.5, "observer_fast_counts": 2, "observer_fast_hold": 0.1, "observer_rest_arm_speed": 0.4})"));
  EXPECT_FALSE(fs::exists(fs::path(dir) / "heatmap_nominal.png"));  // no --robustness
  // The bridge's model-based rate estimates (--rates), said and recorded; and the recovery's impulse.
  const auto o = run_command({RDIP_BIN, "evaluate", policy, "--trials", "1", "--reward-episodes", "2", "--encoders",
                              "--rates", "observer", "--observer-bandwidth", "150", "--impulse-dalpha", "3.5",
                              "--impulse-spread", "0.1", "--recover-s", "2.5", "--out-dir", dir});
  ASSERT_EQ(o.exit_code, 0) << o.err;
  const Json recovery = report_in(dir)["recovery"];
  EXPECT_EQ(recovery["impulse_dalpha"], 3.5);
  EXPECT_EQ(recovery["impulse_dbeta"], 6.0);
  EXPECT_EQ(recovery["impulse_spread"], 0.1);
  EXPECT_EQ(recovery["recover_s"], 2.5);
  EXPECT_NE(o.out.find("counts (rates by the observer, 150 rad/s), latency 0 ms"), std::string::npos) << o.out;
  EXPECT_EQ(report_in(dir)["deployed_path"]["rates"], "observer");
  EXPECT_EQ(report_in(dir)["deployed_path"]["observer_bandwidth"], 150.0);
  EXPECT_EQ(report_in(dir)["deployed_path"]["observer_rest_bandwidth"], 50.0);
  const auto c = run_command({RDIP_BIN, "evaluate", policy, "--trials", "1", "--reward-episodes", "2", "--encoders",
                              "--rates", "compensated", "--out-dir", dir});
  ASSERT_EQ(c.exit_code, 0) << c.err;
  EXPECT_EQ(report_in(dir)["deployed_path"]["rates"], "compensated");
  EXPECT_FALSE(report_in(dir)["deployed_path"].contains("observer_bandwidth"));
  const auto d = run_command({RDIP_BIN, "evaluate", policy, "--trials", "1", "--reward-episodes", "2", "--encoders",
                              "--rates", "difference", "--out-dir", dir});
  ASSERT_EQ(d.exit_code, 0) << d.err;
  EXPECT_NE(d.out.find("counts (rates by the backward difference), latency 0 ms"), std::string::npos) << d.out;
  EXPECT_EQ(report_in(dir)["deployed_path"]["rates"], "difference");
  EXPECT_FALSE(report_in(dir)["deployed_path"].contains("observer_bandwidth"));
}

// The catch's LQR weights are taken and recorded in the report (that they reach the LQR:
// control::catch_lqr(env, catching, lqr), as the controller service's --lqr-q); the factors by second are
// printed.
TEST(EvaluateCli, LqrWeightsAreTakenAndRecorded) {
  const std::string policy = zero_policy("evaluate_cli_lqr.rdpol");
  const std::string dir = testing::TempDir() + "evaluate_cli_lqr";
  fs::remove_all(dir);
  const auto r = run_command({RDIP_BIN, "evaluate", policy, "--trials", "1", "--reward-episodes", "2", "--lqr-catch",
                              "--lqr-q", "10", "100", "100", "0.1", "1", "1", "--lqr-r", "0.2", "--lqr-robust", "0.05",
                              "--out-dir", dir});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(report_in(dir)["lqr_q"], Json({10, 100, 100, 0.1, 1, 1}));
  EXPECT_EQ(report_in(dir)["lqr_r"], 0.2);
  EXPECT_EQ(report_in(dir)["lqr_robust"], 0.05);
  EXPECT_NE(r.out.find("Eq. (16)'s factors by second (episodes still running):\n    u      "), std::string::npos) << r.out;
}

// --controller-params: the catch's LQR designed on a rig's model, recorded beside the plant's;
// a report on Table 2 has neither line.
TEST(EvaluateCli, TheControllersModelIsTakenAndRecorded) {
  const std::string policy = zero_policy("evaluate_cli_model.rdpol");
  const std::string dir = testing::TempDir() + "evaluate_cli_model", rig = RDIP_SOURCE_DIR "/tests/data/rig_b.yaml";
  fs::remove_all(dir);
  const auto r = run_command({RDIP_BIN, "evaluate", policy, "--trials", "1", "--reward-episodes", "2", "--lqr-catch",
                              "--params", rig, "--controller-params", rig, "--out-dir", dir});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string json = read_file(fs::path(dir) / "report.json");
  EXPECT_EQ(Json::parse(json)["plant_params_off_table2"]["M1"], 0.20944) << json;
  EXPECT_EQ(Json::parse(json)["controller_params_off_table2"]["M1"], 0.20944) << json;
  const auto plain = run_command({RDIP_BIN, "evaluate", policy, "--trials", "1", "--reward-episodes", "2", "--lqr-catch",
                                  "--out-dir", dir});
  ASSERT_EQ(plain.exit_code, 0) << plain.err;
  EXPECT_EQ(read_file(fs::path(dir) / "report.json").find("off_table2"), std::string::npos);
  const auto alone = run_command({RDIP_BIN, "evaluate", policy, "--controller-params", rig});
  EXPECT_EQ(alone.exit_code, 2);
  EXPECT_NE(alone.err.find("--controller-params takes effect only with --lqr-catch or --plan"), std::string::npos) << alone.err;
  const auto missing = run_command({RDIP_BIN, "evaluate", policy, "--lqr-catch", "--controller-params", "/nonexistent.yaml"});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("--controller-params: "), std::string::npos) << missing.err;
}

// --plan: the controller refined by fresh plans, said on stdout and in report.json.
TEST(EvaluateCli, PlanningAtRunTimeIsTakenAndRecorded) {
  const std::string policy = zero_policy("evaluate_cli_plan.rdpol");
  const std::string dir = testing::TempDir() + "evaluate_cli_plan";
  fs::remove_all(dir);
  const auto r = run_command({RDIP_BIN, "evaluate", policy, "--trials", "1", "--reward-episodes", "2", "--plan",
                              "--plan-samples", "8", "--plan-horizon", "10", "--plan-sigma", "0.5", "--plan-threads",
                              "2", "--out-dir", dir});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("planning at run time (--plan): a fresh MPPI plan at every step from the measured state, 8 "
                       "samples over 10 steps, sigma 0.5"),
            std::string::npos) << r.out;
  EXPECT_EQ(report_in(dir)["planning"]["samples"], 8);
  EXPECT_EQ(report_in(dir)["planning"]["horizon_steps"], 10);
}

TEST(EvaluateCli, BadInputIsOneLineAndExitTwo) {
  const std::string junk = testing::TempDir() + "evaluate_cli_junk.rdpol";
  std::ofstream(junk) << "this is not a policy file, only some text";
  for (const auto& [args, text] : std::vector<std::pair<std::vector<std::string>, std::string>>{
           {{junk}, "bad magic"},
           {{testing::TempDir() + "missing.rdpol"}, "cannot open"},
           {{zero_policy("evaluate_cli_z2.rdpol"), "--set", "M1=0"}, "M1 must be > 0"},
           {{zero_policy("evaluate_cli_z3.rdpol"), "--trials", "0"}, "--trials: must be in [1, 100000], got 0"},
           {{zero_policy("evaluate_cli_z28.rdpol"), "--trials", "1000000000"}, "--trials: must be in [1, 100000], got 1000000000"},
           {{zero_policy("evaluate_cli_z29.rdpol"), "--recover-s", "1e9"}, "--recover-s: must be in (0, 3600], got 1e9"},
           {{zero_policy("evaluate_cli_z30.rdpol"), "--min-success", "nan"}, "must be in [0, 1], got nan"},
           {{zero_policy("evaluate_cli_z31.rdpol"), "--min-success", "5"}, "must be in [0, 1], got 5"},
           {{zero_policy("evaluate_cli_z32.rdpol"), "--min-reward", "nan"}, "must be a finite number >= 0, got nan"},
           {{zero_policy("evaluate_cli_z33.rdpol"), "--seed", "-1"}, "--seed: must be a whole number >= 0, got -1"},
           {{zero_policy("evaluate_cli_z4.rdpol"), "--latency-ms", "10"}, "--latency-ms must be in [0, 9]"},
           {{zero_policy("evaluate_cli_z5.rdpol"), "--latency-ms", "-1"}, "--latency-ms must be in [0, 9]"},
           {{zero_policy("evaluate_cli_z6.rdpol"), "--param-spread", "1"}, "--param-spread: must be in [0, 1), got 1"},
           {{zero_policy("evaluate_cli_z7.rdpol"), "--param-spread", "ten"}, "--param-spread"},
           {{zero_policy("evaluate_cli_z8.rdpol"), "--min-robust-success", "0.5"}, "requires --robustness"},
           {{zero_policy("evaluate_cli_z9.rdpol"), "--robustness", "--min-robust-success", "2"}, "--min-robust-success"},
           {{zero_policy("evaluate_cli_z10.rdpol"), "--lqr-catch", "--catch-angle", "0"}, "--catch-angle: must be in (0, 3.15], got 0"},
           {{zero_policy("evaluate_cli_z11.rdpol"), "--lqr-catch", "--catch-rule", "ball"}, "--catch-rule"},
           {{zero_policy("evaluate_cli_z12.rdpol"), "--reward", "shaped"}, "--reward"},
           {{zero_policy("evaluate_cli_z13.rdpol"), "--catch-level", "3"}, "--catch-level requires --lqr-catch"},
           {{zero_policy("evaluate_cli_z14.rdpol"), "--lqr-catch", "--lqr-r", "0"}, "--lqr-r: must be a number > 0, got 0"},
           {{zero_policy("evaluate_cli_z15.rdpol"), "--lqr-catch", "--lqr-q", "1", "100", "100", "0.1", "1", "-1"},
            "--lqr-q: must be a finite number >= 0, got -1"},
           {{zero_policy("evaluate_cli_z16.rdpol"), "--lqr-r", "0.2"}, "--lqr-r requires --lqr-catch"},
           {{zero_policy("evaluate_cli_z16b.rdpol"), "--lqr-catch", "--lqr-robust", "0.7"}, "--lqr-robust"},
           {{zero_policy("evaluate_cli_z17.rdpol"), "--plan", "--plan-samples", "1"}, "--plan-samples: must be in [2, 65536], got 1"},
           {{zero_policy("evaluate_cli_z18.rdpol"), "--plan-samples", "8"}, "--plan-samples requires --plan"},
           {{zero_policy("evaluate_cli_z19.rdpol"), "--plan", "--plan-threads", "0"}, "--plan-threads: must be in [1, 256], got 0"},
           {{zero_policy("evaluate_cli_z23.rdpol"), "--recover-s", "0"}, "--recover-s: must be in (0, 3600], got 0"},
           {{zero_policy("evaluate_cli_z24.rdpol"), "--impulse-spread", "2"}, "--impulse-spread: must be in [0, 1], got 2"},
           {{zero_policy("evaluate_cli_z20.rdpol"), "--encoders", "--rates", "kalman"},
            "--rates: unknown rate estimate \"kalman\" (difference, compensated or observer)"},
           {{zero_policy("evaluate_cli_z21.rdpol"), "--rates", "observer"}, "--rates observer needs --encoders"},
           {{zero_policy("evaluate_cli_z25.rdpol"), "--rates", "difference"}, "--rates difference needs --encoders"},
           {{zero_policy("evaluate_cli_z26.rdpol"), "--observer-bandwidth", "200"},
            "--observer-bandwidth takes effect only with --encoders"},
           {{zero_policy("evaluate_cli_z27.rdpol"), "--encoders", "--rates", "compensated", "--observer-bandwidth", "100"},
            "--observer-bandwidth takes effect only with the observer, not --rates compensated"},
           {{zero_policy("evaluate_cli_z22.rdpol"), "--encoders", "--rates", "observer", "--observer-bandwidth", "0"},
            "--observer-bandwidth: must be in (0, 2000], got 0"},
           {{zero_policy("evaluate_cli_z41.rdpol"), "--observer-rest-bandwidth", "25"},
            "--observer-rest-bandwidth takes effect only with --encoders"},
           {{zero_policy("evaluate_cli_z42.rdpol"), "--encoders", "--rates", "difference", "--observer-dead-zone", "0"},
            "--observer-dead-zone takes effect only with the observer, not --rates difference"},
           {{zero_policy("evaluate_cli_z43.rdpol"), "--encoders", "--observer-dead-zone", "-1"},
            "--observer-dead-zone: must be in [0, 10], got -1"},
           {{zero_policy("evaluate_cli_z40.rdpol"), "--encoders", "--observer-rest-arm-speed", "-1"},
            "--observer-rest-arm-speed: must be in [0, 100], got -1"},
       }) {
    std::vector<std::string> argv{RDIP_BIN, "evaluate"};
    argv.insert(argv.end(), args.begin(), args.end());
    const auto r = run_command(argv);
    EXPECT_EQ(r.exit_code, 2) << text;
    const auto lines = split_lines(r.err);
    ASSERT_EQ(lines.size(), 1u) << r.err;
    EXPECT_NE(lines[0].find(text), std::string::npos) << lines[0];
  }
}

// A bad value is refused as the command line is read (before the policy is loaded), naming the
// flag as typed and the value.
TEST(EvaluateCli, BadValuesNameTheFlag) {
  const std::string policy = zero_policy("evaluate_cli_values.rdpol");
  struct Case {
    std::vector<std::string> args;
    std::string flag, value;
  };
  for (const Case& c : std::vector<Case>{
           {{"--reward-episodes", "0"}, "--reward-episodes", "0"},
           {{"--reward-episodes", "20000000"}, "--reward-episodes", "20000000"},
           {{"--angle-tol", "0"}, "--angle-tol", "0"},
           {{"--rate-tol", "nan"}, "--rate-tol", "nan"},
           {{"--max-arm-speed", "-1"}, "--max-arm-speed", "-1"},
           {{"--impulse-dalpha", "nan"}, "--impulse-dalpha", "nan"},
           {{"--impulse-dbeta", "inf"}, "--impulse-dbeta", "inf"},
           {{"--impulse-spread", "-0.1"}, "--impulse-spread", "-0.1"},
           {{"--recover-s", "3601"}, "--recover-s", "3601"},
           {{"--lqr-catch", "--lqr-q", "1", "1", "1", "1", "1", "nan"}, "--lqr-q", "nan"},
           {{"--lqr-catch", "--lqr-r", "inf"}, "--lqr-r", "inf"},
           {{"--plan", "--plan-horizon", "0"}, "--plan-horizon", "0"},
           {{"--plan", "--plan-sigma", "0"}, "--plan-sigma", "0"},
           {{"--plan", "--plan-temperature", "-1"}, "--plan-temperature", "-1"},
           {{"--plan", "--plan-iterations", "0"}, "--plan-iterations", "0"},
       }) {
    std::vector<std::string> argv{RDIP_BIN, "evaluate", policy};
    argv.insert(argv.end(), c.args.begin(), c.args.end());
    test::expect_refused_naming(argv, c.flag, c.value);
  }
}

}  // namespace
}  // namespace rdip

namespace rdip::test {
namespace {

// `rdip export-onnx`: writes the model and checks the graph against the policy (issue 7).
TEST(ExportOnnxCli, WritesAndChecksTheModel) {
  const auto dir = std::filesystem::temp_directory_path() / "rdip_export_onnx_cli";
  std::filesystem::create_directories(dir);
  const std::string policy = (dir / "zero.rdpol").string(), out = (dir / "zero.onnx").string();
  ASSERT_TRUE(policy::Policy::zero(13, 1).save(policy).ok());
  const auto r = run_command({RDIP_BIN, "export-onnx", policy, out});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("differ from the policy's by at most 0"), std::string::npos) << r.out;
  EXPECT_TRUE(std::filesystem::exists(out));
  const auto bad = run_command({RDIP_BIN, "export-onnx", (dir / "missing.rdpol").string(), out});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("missing.rdpol"), std::string::npos) << bad.err;
  // The policy as its own output is refused, and kept.
  const std::string before = read_file(policy);
  const auto self = run_command({RDIP_BIN, "export-onnx", policy, policy});
  EXPECT_EQ(self.exit_code, 2);
  EXPECT_NE(self.err.find("is the input"), std::string::npos) << self.err;
  EXPECT_EQ(read_file(policy), before);
  for (const auto& e : std::filesystem::directory_iterator(dir))  // no temporary left
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace rdip::test
