// `rdip-lab finetune` end to end: the real binary on an exported policy, its three files, an exact
// resume, and bad input.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "policy/policy.h"
#include "test_util/refused.h"
#include "test_util/run_command.h"

namespace rdip {
namespace {

namespace fs = std::filesystem;
using test::read_file;
using test::run_command;
using test::split_lines;

// A fresh directory and the do-nothing policy in it.
std::string setup(const std::string& name) {
  const fs::path dir = fs::path(testing::TempDir()) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  EXPECT_TRUE(policy::Policy::zero(10, 1).save((dir / "zero.rdpol").string()).ok());
  return dir.string();
}

// --pairs "" leaves --pairs out (the other methods refuse it).
std::vector<std::string> small_run(const std::string& dir, const std::string& out, const std::string& iterations,
                                   const std::string& pairs = "2") {
  std::vector<std::string> v = {RDIP_LAB_BIN, "finetune", dir + "/zero.rdpol", "--out", dir + "/" + out, "--iterations",
                                iterations, "--episodes", "3", "--episode-steps", "40", "--validate-every", "2",
                                "--validate-episodes", "4", "--seed", "5"};
  if (!pairs.empty()) v.insert(v.begin() + 7, {"--pairs", pairs});
  return v;
}

TEST(FinetuneCli, WritesThePolicyItsStateAndTheCurve) {
  const std::string dir = setup("finetune_cli_files");
  const auto r = run_command(small_run(dir, "tuned.rdpol", "4"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("iteration    4:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("done after 4 iterations"), std::string::npos) << r.out;
  auto tuned = policy::Policy::load(dir + "/tuned.rdpol");
  ASSERT_TRUE(tuned.ok()) << tuned.message();
  EXPECT_TRUE(fs::exists(dir + "/tuned.rdpol.es"));
  const auto curve = split_lines(read_file(dir + "/tuned.rdpol.csv"));
  ASSERT_EQ(curve.size(), 6u);  // the header, the start, four iterations
  EXPECT_EQ(curve[0], "iteration,mean_score,best_score,worst_score,gradient_norm,step_norm,validation");
  EXPECT_EQ(curve[1].rfind("0,,,,,,", 0), 0u) << curve[1];
  EXPECT_EQ(curve[5].rfind("4,", 0), 0u) << curve[5];
  // A run's files are never written over.
  const auto again = run_command(small_run(dir, "tuned.rdpol", "4"));
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_NE(again.err.find("exists: give another --out, or --resume"), std::string::npos) << again.err;
  // Nor is a curve of another run's, though OUT itself is new.
  std::ofstream(dir + "/fresh.rdpol.csv") << "my own curve\n";
  const auto curve_kept = run_command(small_run(dir, "fresh.rdpol", "4"));
  EXPECT_EQ(curve_kept.exit_code, 2);
  EXPECT_NE(curve_kept.err.find("fresh.rdpol.csv' exists"), std::string::npos) << curve_kept.err;
  EXPECT_EQ(read_file(dir + "/fresh.rdpol.csv"), "my own curve\n");
}

// Stopped after 2 iterations and resumed to 4, the optimiser's state is byte for byte the
// uninterrupted run's.
TEST(FinetuneCli, ResumesExactly) {
  const std::string dir = setup("finetune_cli_resume");
  ASSERT_EQ(run_command(small_run(dir, "whole.rdpol", "4")).exit_code, 0);
  ASSERT_EQ(run_command(small_run(dir, "parts.rdpol", "2")).exit_code, 0);
  std::ofstream(dir + "/parts.rdpol.csv", std::ios::app) << "3,1,1,1,1,1,\n";  // as if killed past the save
  std::ofstream(dir + "/parts.rdpol.csv", std::ios::app) << "\n";  // and a blank row: kept, not fatal
  auto resume = small_run(dir, "parts.rdpol", "4");
  resume.push_back("--resume");
  const auto r = run_command(resume);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(read_file(dir + "/parts.rdpol.es"), read_file(dir + "/whole.rdpol.es"));
  EXPECT_EQ(read_file(dir + "/parts.rdpol.csv"), read_file(dir + "/whole.rdpol.csv"));
  // A resume with other options is refused, the state untouched; --threads may change, and a
  // value is compared, not its spelling (--lr 0.001 is the default 1e-3).
  const std::string state = read_file(dir + "/parts.rdpol.es");
  auto refused = [&](std::vector<std::string> extra, const std::string& message, bool drop_seed = false) {
    auto v = small_run(dir, "parts.rdpol", "6");
    if (drop_seed) v.erase(v.end() - 2, v.end());
    v.push_back("--resume");
    v.insert(v.end(), extra.begin(), extra.end());
    const auto o = run_command(v);
    EXPECT_EQ(o.exit_code, 2) << message;
    EXPECT_NE(o.err.find(message), std::string::npos) << o.err;
    EXPECT_EQ(read_file(dir + "/parts.rdpol.es"), state);
  };
  refused({"--sigma", "0.05"}, "the run's options (" + dir + "/parts.rdpol.args) have '--sigma 0.01' (the default), "
                               "given '--sigma 0.05': give the run's options (only --iterations and --threads may change)");
  refused({"--encoders"}, "have '--encoders false' (the default), given '--encoders true'");
  refused({}, "have '--seed 5', given '--seed 0' (the default)", true);
  const std::string other_start = dir + "/other.rdpol";
  policy::PolicyInfo info;
  info.notes = "another start";
  ASSERT_TRUE(policy::Policy::zero(10, 1, info).save(other_start).ok());
  {
    auto v = small_run(dir, "parts.rdpol", "6");
    v[2] = other_start;
    v.push_back("--resume");
    const auto o = run_command(v);
    EXPECT_EQ(o.exit_code, 2);
    EXPECT_NE(o.err.find("have 'start-policy fnv1a "), std::string::npos) << o.err;
  }
  // An option OUT.args does not name (one added since the run began) left at its default is no
  // difference; given another value it is.
  {
    const std::string args = read_file(dir + "/parts.rdpol.args");
    std::string older;
    for (const auto& line : split_lines(args))
      if (line.rfind("--gamma ", 0) != 0) older += line + "\n";
    std::ofstream(dir + "/parts.rdpol.args") << older;
    refused({"--sigma", "0.05"}, "have '--sigma 0.01' (the default), given '--sigma 0.05'");
    refused({"--method", "es", "--anchor-decay", "0.5"}, "given '--anchor-decay 0.5'");
    std::ofstream(dir + "/parts.rdpol.args") << args;
  }
  // A run from before OUT.args resumes with the options given (and saves them), through the
  // encoders only with --rates named.
  fs::rename(dir + "/parts.rdpol.args", dir + "/parts.rdpol.args.kept");
  refused({"--encoders"}, "parts.rdpol.args' is missing (a run from before it was saved): name the run's rate estimate "
                          "with --rates");
  auto other = small_run(dir, "parts.rdpol", "5");
  other.insert(other.end(), {"--resume", "--threads", "1", "--lr", "0.001"});
  auto o = run_command(other);
  EXPECT_EQ(o.exit_code, 0) << o.err;
  EXPECT_NE(read_file(dir + "/parts.rdpol.args").find("--lr 0.001\n"), std::string::npos);
  // An option OUT.args does not name (added since the run began) at its default is no difference.
  std::string without_gamma;
  for (const auto& line : split_lines(read_file(dir + "/parts.rdpol.args")))
    if (line.rfind("--gamma ", 0) != 0) without_gamma += line + "\n";
  std::ofstream(dir + "/parts.rdpol.args") << without_gamma;
  other = small_run(dir, "parts.rdpol", "6");
  other.insert(other.end(), {"--resume", "--lr", "0.001"});
  o = run_command(other);
  EXPECT_EQ(o.exit_code, 0) << o.err;
  // --keep last: OUT holds the last validated iterate, whatever its validation.
  auto last = small_run(dir, "last.rdpol", "4");
  last.insert(last.end(), {"--keep", "last"});
  const auto l = run_command(last);
  ASSERT_EQ(l.exit_code, 0) << l.err;
  auto kept = policy::Policy::load(dir + "/last.rdpol");
  ASSERT_TRUE(kept.ok());
  EXPECT_NE(kept->info().notes.find("4 iterations"), std::string::npos) << kept->info().notes;
}

// The validation runs through the training's sensing path: the shipped policy's validation
// through the encoders with 2 ms of latency is not its validation on the exact state.
TEST(FinetuneCli, ValidatesOnTheTrainingsSensingPath) {
  const std::string dir = setup("finetune_cli_path");
  const std::string shipped = RDIP_SOURCE_DIR "/policies/rdip.rdpol";
  auto run = [&](const std::string& out, std::vector<std::string> path) {
    std::vector<std::string> args = {RDIP_LAB_BIN, "finetune", shipped, "--out", dir + "/" + out, "--iterations", "1",
                                     "--pairs", "1", "--episodes", "1", "--episode-steps", "20",
                                     "--validate-episodes", "2", "--seed", "5"};
    args.insert(args.end(), path.begin(), path.end());
    const auto r = run_command(args);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    const auto curve = split_lines(read_file(dir + "/" + out + ".csv"));
    EXPECT_GE(curve.size(), 2u);
    return std::make_pair(r.out, curve.size() < 2 ? std::string() : curve[1]);
  };
  const auto [exact_out, exact_start] = run("exact.rdpol", {});
  const auto [path_out, path_start] = run("path.rdpol", {"--encoders", "--latency-ms", "2"});
  EXPECT_EQ(exact_out.find("on the same sensing path"), std::string::npos) << exact_out;
  EXPECT_NE(path_out.find("on 2 episodes (on the same sensing path, Table 2)"), std::string::npos) << path_out;
  EXPECT_NE(path_out.find(", encoders, rates by the observer, latency 2 ms"), std::string::npos) << path_out;
  ASSERT_EQ(exact_start.rfind("0,,,,,,", 0), 0u) << exact_start;
  ASSERT_EQ(path_start.rfind("0,,,,,,", 0), 0u) << path_start;
  EXPECT_NE(std::stod(exact_start.substr(7)), std::stod(path_start.substr(7)));
  // The run's options name the rate estimate, the default's too (so that a later default is not resumed).
  EXPECT_NE(read_file(dir + "/path.rdpol.args").find("--rates observer  (default)\n"), std::string::npos);
  EXPECT_NE(read_file(dir + "/path.rdpol.args").find("--episode-steps 20\n"), std::string::npos);
  EXPECT_EQ(read_file(dir + "/exact.rdpol.args").find("--rates observer"), std::string::npos);
}

// --method apg: the exact gradient (libs/apg) drives the same optimiser, with the same files and
// the same exact resume; what it cannot differentiate is refused.
TEST(FinetuneCli, TheAnalyticGradientRunsAndResumesExactly) {
  const std::string dir = setup("finetune_cli_apg");
  auto apg = [&](const std::string& out, const std::string& iterations) {
    auto v = small_run(dir, out, iterations, "");
    v.insert(v.end(), {"--method", "apg"});
    return v;
  };
  const auto whole = run_command(apg("whole.rdpol", "4"));
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  EXPECT_NE(whole.out.find("analytic gradient"), std::string::npos) << whole.out;
  const auto curve = split_lines(read_file(dir + "/whole.rdpol.csv"));
  ASSERT_EQ(curve.size(), 6u);
  EXPECT_EQ(curve[5].rfind("4,", 0), 0u) << curve[5];
  EXPECT_EQ(curve[5].find(",0,"), std::string::npos) << "a zero gradient or step: " << curve[5];
  ASSERT_EQ(run_command(apg("parts.rdpol", "2")).exit_code, 0);
  auto resume = apg("parts.rdpol", "4");
  resume.push_back("--resume");
  const auto r = run_command(resume);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(read_file(dir + "/parts.rdpol.es"), read_file(dir + "/whole.rdpol.es"));
  EXPECT_EQ(read_file(dir + "/parts.rdpol.csv"), read_file(dir + "/whole.rdpol.csv"));
  auto last = apg("last.rdpol", "2");
  last.insert(last.end(), {"--keep", "last"});
  ASSERT_EQ(run_command(last).exit_code, 0);
  auto kept = policy::Policy::load(dir + "/last.rdpol");
  ASSERT_TRUE(kept.ok());
  EXPECT_NE(kept->info().notes.find("analytic policy gradient, 2 iterations"), std::string::npos) << kept->info().notes;

  auto caught = apg("caught.rdpol", "2");
  caught.push_back("--lqr-catch");
  const auto c = run_command(caught);
  EXPECT_EQ(c.exit_code, 2);
  EXPECT_NE(c.err.find("drop --lqr-catch"), std::string::npos) << c.err;
  auto sensed = apg("sensed.rdpol", "2");
  sensed.push_back("--encoders");
  const auto e = run_command(sensed);
  EXPECT_EQ(e.exit_code, 2);
  EXPECT_NE(e.err.find("needs the exact state"), std::string::npos) << e.err;
  EXPECT_FALSE(fs::exists(dir + "/caught.rdpol"));
  EXPECT_FALSE(fs::exists(dir + "/sensed.rdpol"));
}

// --method shac: the critic's warm-up, then the actor; the state in OUT.shac resumes exactly.
TEST(FinetuneCli, ShortHorizonActorCriticRunsAndResumesExactly) {
  const std::string dir = setup("finetune_cli_shac");
  auto shac = [&](const std::string& out, const std::string& iterations) {
    return std::vector<std::string>{RDIP_LAB_BIN, "finetune", dir + "/zero.rdpol", "--out", dir + "/" + out, "--method",
                                    "shac", "--iterations", iterations, "--warmup", "3", "--episodes", "4",
                                    "--episode-steps", "30", "--window", "10", "--validate-every", "2",
                                    "--validate-episodes", "4", "--seed", "5"};
  };
  const auto whole = run_command(shac("whole.rdpol", "5"));
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  EXPECT_NE(whole.out.find("3 critic-only iterations, then 5 with the actor"), std::string::npos) << whole.out;
  EXPECT_NE(whole.out.find("done after 8 iterations"), std::string::npos) << whole.out;
  const auto curve = split_lines(read_file(dir + "/whole.rdpol.csv"));
  ASSERT_EQ(curve.size(), 10u);  // the header, the start, eight iterations
  EXPECT_EQ(curve[0], "iteration,window_objective,critic_loss,mean_value,actor_grad_norm,episodes_ended,ended_return,validation");
  EXPECT_TRUE(fs::exists(dir + "/whole.rdpol.shac"));
  ASSERT_EQ(run_command(shac("parts.rdpol", "1")).exit_code, 0);  // stops at 4, inside the actor's part
  auto resume = shac("parts.rdpol", "5");
  resume.push_back("--resume");
  const auto r = run_command(resume);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(read_file(dir + "/parts.rdpol.shac"), read_file(dir + "/whole.rdpol.shac"));
  EXPECT_EQ(read_file(dir + "/parts.rdpol.csv"), read_file(dir + "/whole.rdpol.csv"));
  auto kept = policy::Policy::load(dir + "/whole.rdpol");
  ASSERT_TRUE(kept.ok());
  auto caught = shac("caught.rdpol", "2");
  caught.push_back("--lqr-catch");
  const auto c = run_command(caught);
  EXPECT_EQ(c.exit_code, 2);
  EXPECT_NE(c.err.find("drop --lqr-catch"), std::string::npos) << c.err;
  auto sensed = shac("sensed.rdpol", "2");
  sensed.push_back("--encoders");
  const auto e = run_command(sensed);
  EXPECT_EQ(e.exit_code, 2);
  EXPECT_NE(e.err.find("needs the exact state"), std::string::npos) << e.err;
  const auto again = run_command(shac("whole.rdpol", "5"));
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_NE(again.err.find("exists: give another --out, or --resume"), std::string::npos) << again.err;
  // Its curve of another run's is not written over either, and a resume with another gamma is
  // refused, the state untouched.
  std::ofstream(dir + "/fresh.rdpol.csv") << "my own curve\n";
  const auto curve_kept = run_command(shac("fresh.rdpol", "5"));
  EXPECT_EQ(curve_kept.exit_code, 2);
  EXPECT_NE(curve_kept.err.find("fresh.rdpol.csv' exists"), std::string::npos) << curve_kept.err;
  EXPECT_EQ(read_file(dir + "/fresh.rdpol.csv"), "my own curve\n");
  const std::string state = read_file(dir + "/parts.rdpol.shac");
  auto other = shac("parts.rdpol", "7");
  other.insert(other.end(), {"--resume", "--gamma", "0.9"});
  const auto o = run_command(other);
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_NE(o.err.find("have '--gamma 0.99' (the default), given '--gamma 0.9'"), std::string::npos) << o.err;
  EXPECT_EQ(read_file(dir + "/parts.rdpol.shac"), state);
}

TEST(FinetuneCli, BadInputIsRefused) {
  const std::string dir = setup("finetune_cli_bad");
  const auto p = run_command(small_run(dir, "a.rdpol", "2", "0"));
  EXPECT_EQ(p.exit_code, 2);
  EXPECT_NE(p.err.find("--pairs: must be in [1, 1024], got 0"), std::string::npos) << p.err;
  auto resume = small_run(dir, "never.rdpol", "2");
  resume.push_back("--resume");
  const auto n = run_command(resume);
  EXPECT_EQ(n.exit_code, 2);
  EXPECT_NE(n.err.find("--resume: no state"), std::string::npos) << n.err;
  const auto missing = run_command({RDIP_LAB_BIN, "finetune", dir + "/nothing.rdpol", "--out", dir + "/b.rdpol"});
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(missing.err.find("nothing.rdpol"), std::string::npos) << missing.err;
  EXPECT_FALSE(fs::exists(dir + "/b.rdpol"));
  auto late = small_run(dir, "c.rdpol", "2");
  late.insert(late.end(), {"--encoders", "--latency-ms", "10"});
  const auto l = run_command(late);
  EXPECT_EQ(l.exit_code, 2);
  EXPECT_NE(l.err.find("--latency-ms must be in [0, 9]"), std::string::npos) << l.err;
  EXPECT_FALSE(fs::exists(dir + "/c.rdpol"));
  EXPECT_FALSE(fs::exists(dir + "/a.rdpol"));
  // An option of another method is refused, not ignored.
  for (const auto& [extra, message] : std::vector<std::pair<std::vector<std::string>, std::string>>{
           {{"--window", "50"}, "--window takes effect only with --method shac, not es"},
           {{"--method", "apg", "--sigma", "0.1"}, "--sigma takes effect only with --method es, not apg"},
           {{"--method", "shac", "--threads", "1"}, "--threads takes effect only with --method es or apg, not shac"}}) {
    auto v = small_run(dir, "e.rdpol", "2", "");
    v.insert(v.end(), extra.begin(), extra.end());
    const auto r = run_command(v);
    EXPECT_EQ(r.exit_code, 2) << message;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir + "/e.rdpol"));
  }
  // --method shac runs on the exact state: the rate-estimate options are refused, not ignored.
  for (const auto& [extra, message] : std::vector<std::pair<std::vector<std::string>, std::string>>{
           {{"--rates", "difference"}, "--rates difference needs --encoders"},
           {{"--observer-bandwidth", "200"}, "--observer-bandwidth takes effect only with --encoders"}}) {
    auto shac = small_run(dir, "d.rdpol", "2", "");
    shac.insert(shac.end(), {"--method", "shac"});
    shac.insert(shac.end(), extra.begin(), extra.end());
    const auto r = run_command(shac);
    EXPECT_EQ(r.exit_code, 2) << message;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir + "/d.rdpol"));
  }
}

// A bad value is refused as the command line is read (before the policy is loaded or a file
// written), naming the flag as typed and the value; the start shares, naming both.
TEST(FinetuneCli, BadValuesNameTheFlag) {
  const std::string dir = setup("finetune_cli_values");
  const std::vector<std::string> base = {RDIP_LAB_BIN, "finetune", dir + "/zero.rdpol", "--out", dir + "/f.rdpol"};
  for (const auto& [flag, value] : std::vector<std::pair<std::string, std::string>>{
           {"--iterations", "0"}, {"--pairs", "-1"}, {"--sigma", "0"}, {"--lr", "nan"}, {"--anchor-decay", "-1"},
           {"--threads", "257"}, {"--episodes", "0"}, {"--episode-steps", "0"}, {"--start-at-equilibrium", "2"},
           {"--start-at-target", "-1"}, {"--target-start-rate", "inf"}, {"--param-spread", "1"},
           {"--validate-every", "0"}, {"--validate-episodes", "0"}, {"--adjoint-clip", "-1"}, {"--window", "0"},
           {"--warmup", "-1"}, {"--actor-lr", "nan"}, {"--critic-lr", "0"}, {"--gamma", "0"}, {"--gamma", "1.5"},
       }) {
    auto args = base;
    args.insert(args.end(), {flag, value});
    test::expect_refused_naming(args, flag, value);
  }
  for (const char* method : {"es", "shac"}) {
    auto args = base;
    args.insert(args.end(), {"--method", method, "--start-at-target", "0.8"});
    const auto r = run_command(args);
    EXPECT_EQ(r.exit_code, 2) << method << ": " << r.err;
    EXPECT_NE(r.err.find("--start-at-equilibrium (0.25) + --start-at-target (0.8) must be at most 1"), std::string::npos)
        << r.err;
  }
  EXPECT_FALSE(fs::exists(dir + "/f.rdpol"));
}

}  // namespace
}  // namespace rdip
