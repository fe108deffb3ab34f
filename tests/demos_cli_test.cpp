// `rdip-lab demos` and `rdip train --local --demos` end to end: the real binary writes
// demonstrations from the shipped policy refined by MPPI, appends to them, and a training run
// mixes them into its batches; bad input gets one line and exit status 2, nothing stored is lost.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <tuple>

#include "policy/policy.h"
#include "test_util/refused.h"
#include "test_util/run_command.h"
#include "trainer/demos.h"

namespace rdip {
namespace {

namespace fs = std::filesystem;
using test::run_command;

const std::string kPolicy = RDIP_SOURCE_DIR "/policies/rdip.rdpol";
const std::string kTeacher = RDIP_SOURCE_DIR "/policies/teacher_j2815680.rdpol";

std::string fresh(const std::string& name) {
  const std::string p = testing::TempDir() + "demos_cli_" + name;
  fs::remove_all(p);
  return p;
}

std::vector<std::string> demos_run(const std::string& out, const std::string& steps) {
  return {RDIP_LAB_BIN, "demos", kPolicy, "--out", out, "--steps", steps, "--episode-steps", "25", "--samples", "8",
          "--horizon", "10", "--lqr-catch", "--start-at-equilibrium", "0.5", "--seed", "4"};
}

std::vector<std::string> train_run(const std::string& dir, const std::string& demos) {
  return {RDIP_BIN, "train", "--local", "--run-dir", dir, "--steps", "800", "--envs", "4", "--learning-starts", "400",
          "--batch", "32", "--actor-hidden", "32,32", "--critic-hidden", "32,32", "--buffer", "10000",
          "--progress-every", "0.2", "--demos", demos, "--demo-fraction", "0.5", "--bc-weight", "0.1"};
}

TEST(DemosCli, WritesAppendsAndTrainsWithThem) {
  const std::string f = fresh("d.bin");
  const auto r = run_command(demos_run(f, "60"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("done: 60 steps"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("without the planner, same starts: "), std::string::npos) << r.out;
  auto d = trainer::load_demos(f);
  ASSERT_TRUE(d.ok()) << d.message();
  EXPECT_EQ(d->size(), 60u);
  EXPECT_EQ(d->ep_encoding, policy::EpEncoding::kOneHot);  // the shipped policy's
  EXPECT_EQ(d->obs_size, 13);  // sin, cos of three angles, three rates, a one-hot EP
  EXPECT_NE(d->notes.find("MPPI 8 samples, horizon 10"), std::string::npos) << d->notes;
  for (float a : d->act) EXPECT_LE(std::abs(a), 1.0f);

  // The file exists: refused without --append (unchanged), added to with it.
  const auto again = run_command(demos_run(f, "10"));
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_NE(again.err.find("exists"), std::string::npos) << again.err;
  EXPECT_EQ(trainer::load_demos(f)->size(), 60u);
  auto more = demos_run(f, "20");
  more.push_back("--append");
  const auto appended = run_command(more);
  ASSERT_EQ(appended.exit_code, 0) << appended.err;
  EXPECT_EQ(trainer::load_demos(f)->size(), 80u);

  // Training in another encoding than the demonstrations' is refused, naming the file.
  const std::string dir = fresh("run");
  const auto wrong = run_command(train_run(dir, f));
  EXPECT_EQ(wrong.exit_code, 2);
  EXPECT_NE(wrong.err.find(f), std::string::npos) << wrong.err;
  EXPECT_NE(wrong.err.find("EP encoding"), std::string::npos) << wrong.err;
  // In theirs it trains, and --resume reads them again.
  auto right = train_run(dir, f);
  for (const char* a : {"--ep-encoding", "onehot", "--rate-scale", "0.1"}) right.push_back(a);
  const auto trained = run_command(right);
  ASSERT_EQ(trained.exit_code, 0) << trained.err;
  EXPECT_NE(trained.out.find("done after 800 steps"), std::string::npos) << trained.out;
  EXPECT_NE(trained.out.find("  bc "), std::string::npos) << trained.out;  // the cloning error is reported
  {  // ... and kept in progress.csv, its last column
    std::ifstream csv(fs::path(dir) / "progress.csv");
    std::string header, row, last;
    std::getline(csv, header);
    while (std::getline(csv, row)) last = row;
    EXPECT_EQ(header.substr(header.rfind(',') + 1), "bc_error");
    ASSERT_NE(last.rfind(','), std::string::npos);
    EXPECT_GT(std::stod(last.substr(last.rfind(',') + 1)), 0.0) << last;
  }
  const auto resumed = run_command({RDIP_BIN, "train", "--local", "--resume", "--run-dir", dir, "--steps", "1200"});
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_NE(resumed.out.find("done after 1200 steps"), std::string::npos) << resumed.out;
}

// DAgger: the deployed controller acts and the planner labels; the labels train a policy with
// rdip-lab distill, not a critic (rdip train refuses them).
TEST(DemosCli, LabelsOnlyFeedDistillNotTrain) {
  const std::string f = fresh("labels.bin");
  auto args = demos_run(f, "100");
  args.push_back("--label-only");
  const auto r = run_command(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("the deployed controller's mean return"), std::string::npos) << r.out;
  auto d = trainer::load_demos(f);
  ASSERT_TRUE(d.ok()) << d.message();
  EXPECT_TRUE(d->labels_only);
  ASSERT_EQ(d->size(), 100u);
  std::size_t differ = 0;
  for (std::size_t i = 0; i < d->size(); ++i) differ += d->act[i] != d->label[i];
  EXPECT_GT(differ, 10u) << "the planner's labels should differ from the deployed actions";
  // Labels and planner transitions do not mix in one file.
  const std::string planned = fresh("planned.bin");
  ASSERT_EQ(run_command(demos_run(planned, "20")).exit_code, 0);
  auto mixed = demos_run(f, "10");
  mixed.push_back("--append");
  const auto refused = run_command(mixed);
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find("labels only"), std::string::npos) << refused.err;
  EXPECT_EQ(trainer::load_demos(f)->size(), 100u);

  auto train = train_run(fresh("labels_run"), f);
  for (const char* a : {"--ep-encoding", "onehot", "--rate-scale", "0.1"}) train.push_back(a);
  const auto trained = run_command(train);
  EXPECT_EQ(trained.exit_code, 2);
  EXPECT_NE(trained.err.find("rdip-lab distill"), std::string::npos) << trained.err;

  const std::string out = fresh("distilled.rdpol");
  const auto distilled = run_command({RDIP_LAB_BIN, "distill", kPolicy, "--demos", f + "," + planned, "--out", out,
                                      "--epochs", "3", "--batch", "16", "--holdout", "0.2", "--holdout-block", "10"});
  ASSERT_EQ(distilled.exit_code, 0) << distilled.err;
  EXPECT_NE(distilled.out.find("120 labels from 2 file(s)"), std::string::npos) << distilled.out;
  EXPECT_NE(distilled.out.find("epoch   3: train mse"), std::string::npos) << distilled.out;
  EXPECT_NE(distilled.out.find("wrote " + out), std::string::npos) << distilled.out;
  // The written policy runs (it is evaluated like any other).
  const auto evaluated = run_command({RDIP_BIN, "evaluate", out, "--trials", "1", "--reward-episodes", "1",
                                      "--lqr-catch"});
  EXPECT_EQ(evaluated.exit_code, 0) << evaluated.err;
  // With the mirror: said on stdout and in the written policy's notes.
  const std::string mirrored = fresh("mirrored.rdpol");
  const auto m = run_command({RDIP_LAB_BIN, "distill", kPolicy, "--demos", f, "--out", mirrored, "--epochs", "2", "--batch",
                              "16", "--holdout", "0.2", "--holdout-block", "10", "--mirror"});
  ASSERT_EQ(m.exit_code, 0) << m.err;
  EXPECT_NE(m.out.find("seed 0, mirrored"), std::string::npos) << m.out;
  auto mp = policy::Policy::load(mirrored);
  ASSERT_TRUE(mp.ok()) << mp.message();
  EXPECT_NE(mp->info().notes.find("seed 0, mirrored; kept epoch"), std::string::npos) << mp->info().notes;
  // An existing --out is refused and left as it was.
  const auto again = run_command({RDIP_LAB_BIN, "distill", kPolicy, "--demos", f, "--out", out});
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_NE(again.err.find("exists"), std::string::npos) << again.err;
}

// The deployed controller as teacher (no planner): it labels its own transitions, or, given a
// student, the states the student reaches alone.
TEST(DemosCli, TheDeployedControllerTeachesAStudent) {
  const std::string own = fresh("deployed.bin"), taught = fresh("student.bin");
  const std::vector<std::string> base = {RDIP_LAB_BIN, "demos", kPolicy, "--teacher", "deployed", "--lqr-catch",
                                         "--steps", "600", "--episode-steps", "300", "--start-at-equilibrium", "1",
                                         "--seed", "9"};
  auto a = base;
  a.insert(a.end(), {"--out", own});
  const auto r = run_command(a);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto d = trainer::load_demos(own);
  ASSERT_TRUE(d.ok()) << d.message();
  EXPECT_FALSE(d->labels_only);
  EXPECT_EQ(d->label, d->act);  // it acted as it labels
  EXPECT_NE(d->notes.find("--teacher deployed"), std::string::npos) << d->notes;

  // The teacher's student: a policy other than the teacher's (the session-5 one, which alone holds
  // only EP0), so its actions and the labels part.
  auto b = base;
  b.insert(b.end(), {"--out", taught, "--student", kTeacher});
  const auto s = run_command(b);
  ASSERT_EQ(s.exit_code, 0) << s.err;
  EXPECT_NE(s.out.find("the student's mean return"), std::string::npos) << s.out;
  auto l = trainer::load_demos(taught);
  ASSERT_TRUE(l.ok()) << l.message();
  EXPECT_TRUE(l->labels_only);
  std::size_t differ = 0;
  for (std::size_t i = 0; i < l->size(); ++i) differ += std::abs(l->act[i] - l->label[i]) > 1e-3f;
  EXPECT_GT(differ, l->size() / 10) << "the catch's labels should differ from the policy alone";

  // Without --lqr-catch the deployed controller is the policy alone: its own actions.
  const std::string alone = fresh("alone.bin");
  const auto n = run_command({RDIP_LAB_BIN, "demos", kPolicy, "--teacher", "deployed", "--steps", "300", "--episode-steps",
                              "300", "--seed", "9", "--out", alone});
  ASSERT_EQ(n.exit_code, 0) << n.err;
  auto own_actions = trainer::load_demos(alone);
  ASSERT_TRUE(own_actions.ok()) << own_actions.message();
  auto policy = policy::Policy::load(kPolicy);
  ASSERT_TRUE(policy.ok()) << policy.message();
  EXPECT_NE(own_actions->notes.find("--teacher deployed: the policy alone labels"), std::string::npos)
      << own_actions->notes;
  std::vector<float> acts(own_actions->size());
  policy->act(own_actions->obs.data(), static_cast<int>(acts.size()), acts.data());
  for (std::size_t i = 0; i < acts.size(); ++i)  // one column at a time there, all at once here
    EXPECT_NEAR(own_actions->act[i], acts[i], 1e-5f) << i;
}

// Labels on the deployed path (--encoders, --latency-ms): the deployed controller observes
// through the rig's encoders and acts 1 ms late; the file keeps what it observed (the same
// starts as without, measured), says so, and does not mix with ideal-path files, while
// rdip-lab distill takes both.
TEST(DemosCli, LabelsOnTheDeployedPath) {
  const std::string ideal = fresh("ideal_labels.bin"), measured = fresh("measured_labels.bin");
  auto args = demos_run(ideal, "40");
  args.push_back("--label-only");
  ASSERT_EQ(run_command(args).exit_code, 0);
  args[4] = measured;
  for (const char* a : {"--encoders", "--latency-ms", "1"}) args.push_back(a);
  const auto r = run_command(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  auto a = trainer::load_demos(ideal), b = trainer::load_demos(measured);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_NE(b->notes.find("deployed path: encoders 20000/8192/4096 counts, latency 1 physics step(s), rates by the observer"),
            std::string::npos) << b->notes;
  EXPECT_EQ(a->notes.find("deployed path"), std::string::npos) << a->notes;
  EXPECT_NE(b->environment.find("encoders=20000/8192/4096/10\nlatency_steps=1\n"), std::string::npos)
      << b->environment;
  // The first observation: the same start, seen through the encoders (close, not equal).
  ASSERT_EQ(a->obs_size, b->obs_size);
  float most = 0;
  for (int k = 0; k < a->obs_size; ++k) most = std::max(most, std::abs(a->obs[k] - b->obs[k]));
  EXPECT_GT(most, 0.0f);
  EXPECT_LT(most, 0.05f);
  auto append = args;
  append[4] = ideal;
  append.push_back("--append");
  const auto refused = run_command(append);
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find("encoders="), std::string::npos) << refused.err;
  EXPECT_EQ(trainer::load_demos(ideal)->size(), 40u);
  const auto distilled = run_command({RDIP_LAB_BIN, "distill", kPolicy, "--demos", ideal + "," + measured, "--out",
                                      fresh("both.rdpol"), "--epochs", "1", "--batch", "16", "--holdout", "0.25",
                                      "--holdout-block", "10"});
  ASSERT_EQ(distilled.exit_code, 0) << distilled.err;
  EXPECT_NE(distilled.out.find("80 labels from 2 file(s)"), std::string::npos) << distilled.out;
}

TEST(DemosCli, BadInputIsOneLineAndExitTwo) {
  const std::string junk = fresh("junk.bin");
  std::ofstream(junk) << "junk";
  struct Case {
    std::vector<std::string> args;
    std::string says;
  };
  const std::string dir = fresh("bad_run");
  const std::vector<Case> cases = {
      {{RDIP_LAB_BIN, "demos", kPolicy, "--out", fresh("x.bin"), "--catch-level", "3"}, "only with --lqr-catch"},
      {{RDIP_LAB_BIN, "demos", kPolicy, "--out", fresh("y.bin"), "--samples", "1"},
       "--samples: must be in [2, 65536], got 1"},
      {{RDIP_LAB_BIN, "demos", kPolicy, "--out", fresh("q.bin"), "--start-at-equilibrium", "0.6", "--start-at-target", "0.5"},
       "--start-at-equilibrium (0.6) + --start-at-target (0.5) must be at most 1"},
      {{RDIP_LAB_BIN, "demos", kPolicy, "--out", fresh("l.bin"), "--latency-ms", "10"}, "--latency-ms must be in [0, 9]"},
      {{RDIP_LAB_BIN, "demos", kPolicy, "--out", fresh("t.bin"), "--target-start-rate", "6"},
       "--target-start-rate takes effect only with --start-at-target"},
      {{RDIP_LAB_BIN, "demos", fresh("none.rdpol"), "--out", fresh("z.bin")}, "none.rdpol"},
      {{RDIP_LAB_BIN, "demos", kPolicy, "--out", junk, "--append"}, "not a demonstrations file"},
      {{RDIP_BIN, "train", "--local", "--run-dir", dir, "--demo-fraction", "0.5"}, "only with --demos"},
      {{RDIP_BIN, "train", "--local", "--run-dir", dir, "--bc-weight", "0.1"}, "only with --demos"},
      {{RDIP_BIN, "train", "--local", "--run-dir", dir, "--demos", junk, "--bc-weight", "-1"},
       "--bc-weight: must be a finite number >= 0, got -1"},
      {{RDIP_BIN, "train", "--local", "--run-dir", dir, "--demos", junk}, "not a demonstrations file"},
      {{RDIP_BIN, "train", "--workers", "2", "--run-dir", dir, "--demos", junk}, "--local only"},
      {{RDIP_BIN, "train", "--local", "--run-dir", dir, "--demos", junk, "--demo-fraction", "1.5"},
       "--demo-fraction: must be in (0, 1), got 1.5"},
      {{RDIP_BIN, "train", "--local", "--run-dir", dir, "--demos", junk, "--prioritized"}, "not with --prioritized"},
      {{RDIP_LAB_BIN, "demos", kPolicy, "--out", fresh("s.bin"), "--student", kPolicy}, "only with --teacher deployed"},
      {{RDIP_LAB_BIN, "demos", kPolicy, "--out", fresh("u.bin"), "--teacher", "deployed", "--lqr-catch", "--label-only"},
       "give --student"},
      {{RDIP_LAB_BIN, "demos", kPolicy, "--out", fresh("w.bin"), "--teacher", "deployed", "--lqr-catch", "--samples", "8"},
       "--samples is the planner's"},
      {{RDIP_LAB_BIN, "demos", kPolicy, "--out", fresh("v.bin"), "--teacher", "deployed", "--lqr-catch", "--student",
        fresh("nobody.rdpol")}, "nobody.rdpol"},
      {{RDIP_LAB_BIN, "distill", kPolicy, "--demos", junk, "--out", fresh("d1.rdpol")}, "not a demonstrations file"},
      {{RDIP_LAB_BIN, "distill", fresh("none.rdpol"), "--demos", junk, "--out", fresh("d2.rdpol")}, "none.rdpol"},
      {{RDIP_LAB_BIN, "distill", kPolicy, "--demos", fresh("gone.bin"), "--out", fresh("d3.rdpol")}, "gone.bin"},
  };
  for (const Case& c : cases) {
    const auto r = run_command(c.args);
    EXPECT_EQ(r.exit_code, 2) << c.says << ": " << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << r.err;
    EXPECT_EQ(test::split_lines(r.err).size(), 1u) << r.err;
  }
  EXPECT_EQ(std::ifstream(junk).get(), 'j');  // the bad file is left as it was
  // An --out that cannot be written fails at once (status 1), not after the run.
  const std::string nowhere = fresh("no_such_dir") + "/x.bin";
  for (const auto& args : std::vector<std::vector<std::string>>{
           {RDIP_LAB_BIN, "demos", kPolicy, "--out", nowhere, "--steps", "100000000"},
           {RDIP_LAB_BIN, "distill", kPolicy, "--demos", junk, "--out", nowhere}}) {
    const auto r = run_command(args);
    EXPECT_EQ(r.exit_code, 1) << args[1] << ": " << r.err;
    EXPECT_NE(r.err.find("cannot write '" + nowhere + "': No such file or directory"), std::string::npos) << r.err;
  }
}

// A bad value is refused as the command line is read (before the policy or the demonstrations
// are loaded), naming the flag as typed and the value.
TEST(DemosCli, BadValuesNameTheFlag) {
  const std::vector<std::string> demos = {RDIP_LAB_BIN, "demos", kPolicy, "--out", fresh("values.bin")};
  const std::vector<std::string> distill = {RDIP_LAB_BIN, "distill", kPolicy, "--demos", fresh("values_in.bin"), "--out",
                                            fresh("values.rdpol")};
  for (const auto& [base, flag, value] : std::vector<std::tuple<std::vector<std::string>, std::string, std::string>>{
           {demos, "--steps", "0"},
           {demos, "--episode-steps", "0"},
           {demos, "--start-at-equilibrium", "1.5"},
           {demos, "--start-at-target", "-0.1"},
           {demos, "--target-start-angle", "nan"},
           {demos, "--target-start-rate", "-1"},
           {demos, "--param-spread", "1"},
           {demos, "--samples", "1"},
           {demos, "--horizon", "0"},
           {demos, "--sigma", "0"},
           {demos, "--temperature", "inf"},
           {demos, "--iterations", "0"},
           {demos, "--knot-steps", "0"},
           {demos, "--save-every", "nan"},
           {demos, "--planner-seed", "-1"},
           {distill, "--epochs", "0"},
           {distill, "--batch", "0"},
           {distill, "--lr", "1"},
           {distill, "--holdout", "0"},
           {distill, "--holdout-block", "0"},
       }) {
    auto args = base;
    args.insert(args.end(), {flag, value});
    test::expect_refused_naming(args, flag, value);
  }
}

}  // namespace
}  // namespace rdip
