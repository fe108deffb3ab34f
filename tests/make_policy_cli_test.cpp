// `rdip make-policy` end to end on a tiny recipe (every stage, a few candidates each; the bar is
// out of reach of so small a run): the stages in order, the files a user gets, a run stopped in
// the middle of a stage and resumed equals the uninterrupted one, and bad input refused before
// anything is written.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <thread>

#include "rt_process.h"
#include "test_util/refused.h"
#include "test_util/run_command.h"

namespace rdip {
namespace {

namespace fs = std::filesystem;
using test::read_file;
using test::run_command;
using test::split_lines;
using test::without_column;

std::string fresh(const std::string& name) {
  const fs::path dir = fs::path(testing::TempDir()) / name;
  fs::remove_all(dir);
  return dir.string();
}

std::vector<std::string> tiny(const std::string& out, std::vector<std::string> extra = {}) {
  std::vector<std::string> v = {RDIP_BIN, "make-policy", "--out", out, "--seed", "2", "--tqc-steps", "3000",
                                "--candidate-every", "1500", "--envs", "4", "--dagger-rounds", "3", "--dagger-labels",
                                "1000", "--planner-rounds", "2", "--planner-labels", "300", "--es-iterations", "2",
                                "--es-spread-iterations", "2", "--es-extra-rounds", "1", "--trials", "1",
                                "--reward-episodes", "8"};
  v.insert(v.end(), extra.begin(), extra.end());
  return v;
}

// argv with FLAG's value replaced (tiny() gives it) or, when absent, FLAG VALUE added.
std::vector<std::string> with(std::vector<std::string> argv, const std::string& flag, const std::string& value) {
  const auto at = std::find(argv.begin(), argv.end(), flag);
  if (at != argv.end())
    *(at + 1) = value;
  else
    argv.insert(argv.end(), {flag, value});
  return argv;
}

// candidates.csv without its wall-time column.
std::string candidates(const std::string& dir) { return without_column(read_file(dir + "/candidates.csv"), 3); }

TEST(MakePolicyCli, RunsEveryStageAndWritesThePolicyItsReportAndItsLog) {
  const std::string out = fresh("make_policy_whole");
  const auto r = run_command(tiny(out));
  ASSERT_EQ(r.exit_code, 4) << r.out << r.err;  // below the bar: the best candidate is written all the same
  const std::size_t tqc = r.out.find("stage tqc"), dagger = r.out.find("stage dagger"),
                    planner = r.out.find("stage planner"), es = r.out.find("stage es"), report = r.out.find("report: ");
  ASSERT_NE(report, std::string::npos) << r.out;
  EXPECT_TRUE(tqc < dagger && dagger < planner && planner < es && es < report) << r.out;
  EXPECT_NE(r.out.find("below the bar: " + out + "/policy.rdpol"), std::string::npos) << r.out;
  for (const char* f : {"policy.rdpol", "policy.onnx", "candidates.csv", "make_policy.log", "make_policy.args",
                        "status.txt", "report/alone/report.json", "report/deployed/report.json",
                        "report/deployed/matrix_params10.csv"})
    EXPECT_TRUE(fs::exists(out + "/" + f)) << f;
  EXPECT_NE(read_file(out + "/make_policy.log").find("stage dagger"), std::string::npos);
  EXPECT_NE(read_file(out + "/report/deployed/report.json").find("\"controller\": \"policy + LQR catch\""),
            std::string::npos);
  // 2 TQC candidates, 3 DAgger students, 2 planner students, 2 ES parts and, the bar out of
  // reach, one pair more (--es-extra-rounds 1).
  EXPECT_EQ(split_lines(read_file(out + "/candidates.csv")).size(), 1u + 2 + 3 + 2 + 4);
  EXPECT_NE(r.out.find("es: done (both parts and 1 more pairs done)"), std::string::npos) << r.out;
  // An empty --out that exists is the run's (nothing was written into it before it was).
  const std::string empty = fresh("make_policy_empty");
  fs::create_directories(empty);
  const auto in_empty = run_command(
      with(with(with(with(tiny(empty), "--dagger-rounds", "0"), "--planner-rounds", "0"), "--es-iterations", "0"),
           "--es-spread-iterations", "0"));
  EXPECT_EQ(in_empty.exit_code, 4) << in_empty.err;
  EXPECT_NE(read_file(empty + "/make_policy.log").find("started: Table 2"), std::string::npos);
  fs::remove_all(empty);
  // rdip monitor --run shows the run's last view.
  const auto monitor = run_command({RDIP_BIN, "monitor", "--run", out, "--once"});
  EXPECT_EQ(monitor.exit_code, 0) << monitor.err;
  EXPECT_EQ(monitor.out.rfind("done: below the bar after ", 0), 0u) << monitor.out;
  EXPECT_NE(monitor.out.find("report (seed 0): alone "), std::string::npos) << monitor.out;
  // The same directory again is refused, and kept.
  const std::string before = read_file(out + "/candidates.csv");
  const auto again = run_command(tiny(out));
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_NE(again.err.find("is not empty"), std::string::npos) << again.err;
  EXPECT_EQ(read_file(out + "/candidates.csv"), before);

  // Stopped (SIGTERM) inside the DAgger stage and resumed: the same candidates and policy.
  const std::string parts = fresh("make_policy_parts");
  {
    test::Process p(tiny(parts));
    ASSERT_TRUE(p.started());
    ASSERT_TRUE(test::eventually([&] { return read_file(parts + "/status.txt").rfind("dagger 2/5", 0) == 0; },
                                 std::chrono::seconds(120), std::chrono::milliseconds(20)));
    EXPECT_EQ(p.stop(30), 0) << p.out() << p.err();
    EXPECT_NE(p.out().find("stopped; continue with: rdip make-policy --resume --out " + parts), std::string::npos) << p.out();
  }
  // Inside DAgger (or, on a machine fast enough to finish its three tiny rounds before the
  // signal lands, inside ES): a stage in the middle, not between runs.
  const std::string stopped_at = read_file(parts + "/recipe.state");
  EXPECT_TRUE(stopped_at.find("stage dagger") != std::string::npos || stopped_at.find("stage es") != std::string::npos)
      << stopped_at;
  auto resume = tiny(parts, {"--resume", "--threads", "1"});
  const auto resumed = run_command(resume);
  ASSERT_EQ(resumed.exit_code, 4) << resumed.out << resumed.err;
  EXPECT_NE(resumed.out.find("resumed"), std::string::npos);
  EXPECT_EQ(candidates(parts), candidates(out));
  EXPECT_EQ(read_file(parts + "/policy.rdpol"), read_file(out + "/policy.rdpol"));
  EXPECT_EQ(read_file(parts + "/es/part-1.es"), read_file(out + "/es/part-1.es"));
  EXPECT_EQ(read_file(parts + "/es/part-3.es"), read_file(out + "/es/part-3.es"));  // the extra pair
  // A resume with another option that shapes the run is refused, naming it.
  const auto other = run_command(with(tiny(parts, {"--resume"}), "--dagger-rounds", "4"));
  EXPECT_EQ(other.exit_code, 2);
  EXPECT_NE(other.err.find("'--dagger-rounds 3'"), std::string::npos) << other.err;
  EXPECT_EQ(split_lines(other.err).size(), 1u) << other.err;
  EXPECT_NE(resumed.out.find("es: part 3 with parameter spread, on the policy alone's return"), std::string::npos) << resumed.out;

  fs::remove_all(out);
  fs::remove_all(parts);
}

// --es-spread-objective: the spread part's return as asked (each way a different part), and
// saved with the run's options.
TEST(MakePolicyCli, TheSpreadPartsObjectiveIsTheOneAsked) {
  std::string part1;
  for (const std::string how : {"alone", "deployed", "mixed"}) {
    const std::string out = fresh("make_policy_objective_" + how);
    auto argv = with(with(with(with(tiny(out), "--dagger-rounds", "0"), "--planner-rounds", "0"), "--es-extra-rounds", "0"),
                     "--es-iterations", "1");
    const auto r = run_command(with(argv, "--es-spread-objective", how));
    ASSERT_EQ(r.exit_code, 4) << r.out << r.err;
    const std::string said = how == "alone" ? "the policy alone's return" : how == "deployed" ? "the deployed controller's return"
                                                                                              : "the mixed return";
    EXPECT_NE(r.out.find("es: part 1 with parameter spread, on " + said), std::string::npos) << r.out;
    EXPECT_NE(read_file(out + "/make_policy.args").find("--es-spread-objective " + how), std::string::npos);
    const std::string p = read_file(out + "/es/part-1.rdpol");
    EXPECT_NE(p, part1) << how;  // another objective, another iterate
    part1 = p;
    fs::remove_all(out);
  }
  // --es-spread-keep bar: the kept iterate's score by the bar beside its validation.
  const std::string out = fresh("make_policy_keep_bar");
  auto argv = with(with(with(with(tiny(out), "--dagger-rounds", "0"), "--planner-rounds", "0"), "--es-extra-rounds", "0"),
                   "--es-iterations", "1");
  const auto r = run_command(with(argv, "--es-spread-keep", "bar"));
  ASSERT_EQ(r.exit_code, 4) << r.out << r.err;
  const auto kept = split_lines(read_file(out + "/es/part-1.kept"));
  ASSERT_EQ(kept.size(), 2u);
  EXPECT_EQ(kept[0].rfind("validation ", 0), 0u) << kept[0];
  EXPECT_EQ(kept[1].rfind("score ", 0), 0u) << kept[1];
  fs::remove_all(out);
}

// A budget smaller than the stages would take: the TQC stage ends on the clock (its share of
// the budget), the later stages run in what is left, and the best candidate is written with its
// report all the same, exit 4 (below the bar).
TEST(MakePolicyCli, TheBudgetCutsTheTqcStageAndTheBestIsWritten) {
  const std::string out = fresh("make_policy_budget");
  auto argv = with(with(tiny(out), "--tqc-steps", "8000000"), "--candidate-every", "2000");
  argv = with(argv, "--budget", "25s");
  const auto start = std::chrono::steady_clock::now();
  const auto r = run_command(argv);
  const double took = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(r.exit_code, 4) << r.out << r.err;
  EXPECT_NE(r.out.find("tqc: done (the budget's share for it was spent)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("report: "), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(out + "/policy.rdpol"));
  EXPECT_TRUE(fs::exists(out + "/report/deployed/report.json"));
  EXPECT_LT(took, 120) << "the budget was 25 s";  // bounded: the plan, not the 8 M transitions
  fs::remove_all(out);
}

// The TQC stage on the training plane (--workers): the buffer, the learner and a worker as
// processes over DDS (domain 201, this test's own), the learner's candidates scored as they
// appear, the later stages as without it; stopped in the TQC stage and resumed from the plane's
// checkpoint (not bit-exact: the workers run asynchronously), it makes every candidate once.
TEST(MakePolicyCli, TheTqcStageRunsOnTheTrainingPlane) {
  const std::string out = fresh("make_policy_plane");
  // Secured (DDS-Security, the training plane's roles): the plane's services join as them.
  const std::string security = fresh("make_policy_plane_security");
  const auto init = run_command({RDIP_BIN, "security", "init", security, "--roles", "training"});
  ASSERT_EQ(init.exit_code, 0) << init.err;
  auto argv = with(with(tiny(out, {"--workers", "1", "--domain", "201", "--security", security}), "--tqc-steps", "20000"),
                   "--candidate-every", "10000");
  argv = with(with(with(with(argv, "--dagger-rounds", "1"), "--planner-rounds", "0"), "--es-iterations", "0"),
              "--es-spread-iterations", "0");
  {
    test::Process p(argv);
    ASSERT_TRUE(p.started());
    // Stopped once the first candidate is scored (the learner past 10 000 transitions).
    ASSERT_TRUE(test::eventually([&] { return split_lines(read_file(out + "/candidates.csv")).size() >= 2; },
                                 std::chrono::seconds(240), std::chrono::milliseconds(50)))
        << p.out() << p.err();
    EXPECT_EQ(p.stop(120), 0) << p.out() << p.err();
    EXPECT_NE(p.out().find("training plane: buffer, learner and 1 workers on domain 201"), std::string::npos) << p.out();
    EXPECT_NE(p.out().find("DDS-Security from " + security), std::string::npos) << p.out();
  }
  EXPECT_NE(read_file(out + "/recipe.state").find("stage tqc"), std::string::npos);
  EXPECT_TRUE(fs::exists(out + "/tqc/agent.ckpt"));
  EXPECT_TRUE(fs::exists(out + "/tqc/logs/learner.log"));
  EXPECT_TRUE(fs::exists(out + "/tqc/candidates/candidate-00000010000.rdpol"));
  auto resume = argv;
  resume.push_back("--resume");
  const auto r = run_command(with(resume, "--candidate-every", "5000"));
  ASSERT_EQ(r.exit_code, 2) << r.out << r.err;  // another option than the run's: refused, naming it
  EXPECT_NE(r.err.find("'--candidate-every 10000'"), std::string::npos) << r.err;
  const auto resumed = run_command(resume);
  ASSERT_EQ(resumed.exit_code, 4) << resumed.out << resumed.err;
  EXPECT_NE(resumed.out.find("resumed"), std::string::npos);
  // The plane's two candidates, each once, then the DAgger student and the ES parts (the two and,
  // the bar out of reach, one pair more: --es-extra-rounds 1).
  std::vector<std::string> rows = split_lines(read_file(out + "/candidates.csv"));
  ASSERT_EQ(rows.size(), 1u + 2 + 1 + 4) << read_file(out + "/candidates.csv");
  for (int k = 1; k <= 2; ++k)
    EXPECT_EQ(rows[static_cast<std::size_t>(k)].rfind("tqc," + std::to_string(10000 * k) + ",tqc/candidate-", 0), 0u)
        << rows[static_cast<std::size_t>(k)];
  EXPECT_EQ(rows[3].rfind("dagger,", 0), 0u) << rows[3];
  EXPECT_EQ(rows[5].rfind("es,1,", 0), 0u) << rows[5];
  EXPECT_TRUE(fs::exists(out + "/report/deployed/report.json"));
  fs::remove_all(out);
  fs::remove_all(security);
}

TEST(MakePolicyCli, BadInputIsOneLineBeforeAnythingIsWritten) {
  const std::string out = fresh("make_policy_bad");
  const std::string yaml = fs::path(testing::TempDir()) / "make_policy_bad.yaml";
  std::ofstream(yaml) << "M1: -0.2\n";
  struct Case {
    std::vector<std::string> extra;
    std::string says;
  };
  for (const Case& c : std::vector<Case>{{{"--params", "/nonexistent/rig.yaml"}, "/nonexistent/rig.yaml"},
                                          {{"--params", yaml}, "M1"},
                                          {{"--set", "l1=abc"}, "l1"},
                                          {{"--budget", "2x"}, "--budget: must be a duration"},
                                          {{"--budget", "0"}, "--budget: must be at least 1 s"},
                                          {{"--tqc-steps", "0"}, "--tqc-steps"},
                                          {{"--tqc-steps", "3100"}, "--tqc-steps (3100) must be a multiple of --candidate-every (1500)"},
                                          {{"--min-reward", "2000"}, "--min-reward"},
                                          {{"--init-from", "/nonexistent.rdpol"}, "/nonexistent.rdpol"},
                                          {{"--init-from", yaml}, "--init-from: "},
                                          {{"--identify-report", "/nonexistent.json"}, "--identify-report: cannot read"},
                                          {{"--identify-report", yaml}, "--identify-report: "},
                                          {{"--resume"}, "holds no make-policy run"},
                                          {{"--domain", "5"}, "--domain takes effect only with --workers"},
                                          {{"--workers", "1"}, "must be more than its learning starts (10000)"},
                                          {{"--workers", "300"}, "--workers"},
                                          {{"--workers", "1", "--tqc-learners", "2"}, "--tqc-learners 2 takes effect only without --workers"},
                                          {{"--workers", "1", "--domain", "300"}, "--domain: must be in [0, 232], got 300"},
                                          {{"--security", "/nonexistent/sec"}, "--security takes effect only with --workers"},
                                          {{"--workers", "1", "--tqc-steps", "15000", "--security", "/nonexistent/sec"},
                                           "--security: security file /nonexistent/sec/ca.pem: missing"}}) {
    std::vector<std::string> argv = tiny(out);
    for (std::size_t i = 0; i < c.extra.size(); i += 2)
      argv = i + 1 < c.extra.size() ? with(argv, c.extra[i], c.extra[i + 1]) : tiny(out, {c.extra[i]});
    const auto r = run_command(argv);
    EXPECT_EQ(r.exit_code, 2) << c.says << ": " << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << r.err;
    EXPECT_EQ(split_lines(r.err).size(), 1u) << r.err;
    EXPECT_FALSE(fs::exists(out)) << c.says;
  }
}

}  // namespace
}  // namespace rdip
