// `rdip train --local` end to end: the real binary trains, checkpoints, stops on SIGTERM with a
// checkpoint, resumes, and refuses bad input with one line and exit status 2.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <thread>

#include "policy/policy.h"
#include "test_util/run_command.h"

extern char** environ;

namespace rdip {
namespace {

namespace fs = std::filesystem;
using test::run_command;
using test::split_lines;

std::string fresh_dir(const std::string& name) {
  const std::string d = testing::TempDir() + "train_cli_" + name;
  fs::remove_all(d);
  return d;
}

std::vector<std::string> small_run(const std::string& dir, const std::string& steps) {
  return {RDIP_BIN, "train", "--local", "--run-dir", dir, "--steps", steps, "--envs", "4",
          "--learning-starts", "400", "--batch", "32", "--actor-hidden", "32,32",
          "--critic-hidden", "32,32", "--buffer", "10000", "--progress-every", "0.2"};
}

TEST(TrainCli, ShortLocalRunWritesItsRunDirectory) {
  const std::string dir = fresh_dir("short");
  const auto r = run_command(small_run(dir, "2000"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("done after 2000 steps"), std::string::npos) << r.out;
  for (const char* f : {"agent.ckpt", "trainer.state", "policy.rdpol", "progress.csv", "train_args.txt"})
    EXPECT_TRUE(fs::exists(fs::path(dir) / f)) << f;
  EXPECT_TRUE(policy::Policy::load((fs::path(dir) / "policy.rdpol").string()).ok());
  // Running again into the same directory without --resume is refused; nothing is lost.
  const auto again = run_command(small_run(dir, "2000"));
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_NE(again.err.find("already holds a run"), std::string::npos) << again.err;
  // Resume with more steps continues from the checkpoint.
  const auto more = run_command({RDIP_BIN, "train", "--local", "--resume", "--run-dir", dir, "--steps", "3000"});
  ASSERT_EQ(more.exit_code, 0) << more.err;
  EXPECT_NE(more.out.find("done after 3000 steps"), std::string::npos) << more.out;
}

// --fixed-alpha keeps the entropy coefficient where --initial-alpha put it; without it the same
// run tunes it away from there (so the check can fail). --actor-lr is taken and saved for --resume.
TEST(TrainCli, FixedAlphaStaysAtItsStart) {
  auto alphas = [](const std::string& dir) {
    std::ifstream in(fs::path(dir) / "progress.csv");
    std::string line;
    std::getline(in, line);  // header: ..., updates (3), ..., alpha (7), ...
    std::vector<std::string> out;
    while (std::getline(in, line)) {
      std::vector<std::string> f;
      std::stringstream ss(line);
      for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
      if (f.size() > 7 && std::stoll(f[3]) > 0) out.push_back(f[7]);
    }
    return out;
  };
  const std::string fixed = fresh_dir("fixed_alpha"), tuned = fresh_dir("tuned_alpha");
  auto argv = small_run(fixed, "3000");
  argv.insert(argv.end(), {"--initial-alpha", "0.05", "--fixed-alpha", "--actor-lr", "1e-4"});
  const auto r = run_command(argv);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto a = alphas(fixed);
  ASSERT_FALSE(a.empty());
  for (const auto& x : a) EXPECT_FLOAT_EQ(std::stof(x), 0.05f);
  auto argv2 = small_run(tuned, "3000");
  argv2.insert(argv2.end(), {"--initial-alpha", "0.05"});
  ASSERT_EQ(run_command(argv2).exit_code, 0);
  const auto b = alphas(tuned);
  ASSERT_FALSE(b.empty());
  EXPECT_NE(std::stof(b.back()), 0.05f);
  std::ifstream saved(fs::path(fixed) / "train_args.txt");
  const std::string args((std::istreambuf_iterator<char>(saved)), std::istreambuf_iterator<char>());
  EXPECT_NE(args.find("--actor-lr\n1e-4\n"), std::string::npos) << args;
  EXPECT_NE(args.find("--fixed-alpha\n"), std::string::npos) << args;
  const auto more = run_command({RDIP_BIN, "train", "--local", "--resume", "--run-dir", fixed, "--steps", "3500"});
  ASSERT_EQ(more.exit_code, 0) << more.err;
  for (const auto& x : alphas(fixed)) EXPECT_FLOAT_EQ(std::stof(x), 0.05f);
}

// A run started from another run's agent, with starts at its targets; its options (the source
// included) are saved, so --resume replays them, and every checkpoint's policy is kept.
TEST(TrainCli, InitFromAnotherRunAndResume) {
  const std::string src = fresh_dir("init_src"), dir = fresh_dir("init_dst");
  ASSERT_EQ(run_command(small_run(src, "1000")).exit_code, 0);
  auto argv = small_run(dir, "600");
  argv.insert(argv.end(), {"--init-from", src, "--start-at-target", "0.5", "--target-start-angle", "0.1",
                           "--encoders", "--latency-ms", "2", "--param-spread", "0.1"});
  const auto r = run_command(argv);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto more = run_command({RDIP_BIN, "train", "--local", "--resume", "--run-dir", dir, "--steps", "1200"});
  ASSERT_EQ(more.exit_code, 0) << more.err;
  // One update per transition from learning_starts on, in batches of 4 environments: the source
  // made 4 + 600, this run (its own empty store first filled to 400) 4 + 800 more.
  EXPECT_NE(more.out.find("done after 1200 steps, 1408 updates"), std::string::npos) << more.out;
  int kept = 0;
  for (const auto& e : fs::directory_iterator(fs::path(dir) / "policies")) kept += e.path().extension() == ".rdpol";
  EXPECT_GE(kept, 2);
}

// A run through the encoders names its rate estimate in its saved options, the default too; one
// saved before it did (no --rates) ran with the backward difference and resumes with it.
TEST(TrainCli, ResumeKeepsTheRunsRateEstimate) {
  const std::string named = fresh_dir("rates_named"), old = fresh_dir("rates_old");
  auto argv = small_run(named, "600");
  argv.push_back("--encoders");
  ASSERT_EQ(run_command(argv).exit_code, 0);
  EXPECT_NE(test::read_file(named + "/train_args.txt").find("--rates\nobserver\n"), std::string::npos)
      << test::read_file(named + "/train_args.txt");
  argv = small_run(old, "600");
  argv.insert(argv.end(), {"--encoders", "--rates", "difference"});
  ASSERT_EQ(run_command(argv).exit_code, 0);
  // As written before session 14: the options without --rates.
  std::string saved = test::read_file(old + "/train_args.txt");
  const std::string pair = "--rates\ndifference\n";
  ASSERT_NE(saved.find(pair), std::string::npos) << saved;
  saved.erase(saved.find(pair), pair.size());
  std::ofstream(old + "/train_args.txt") << saved;
  // Read as the observer, the environment's snapshot (the difference's) would be refused.
  const auto more = run_command({RDIP_BIN, "train", "--local", "--resume", "--run-dir", old, "--steps", "800"});
  ASSERT_EQ(more.exit_code, 0) << more.err;
  EXPECT_NE(more.out.find("done after 800 steps"), std::string::npos) << more.out;
}

// A run with the level catch resumes: CLI11 saves --catch-rule as the enum's number (1), which
// the option's own check must take again.
TEST(TrainCli, ResumeKeepsTheCatchRule) {
  const std::string dir = fresh_dir("catch_rule");
  auto argv = small_run(dir, "600");
  argv.insert(argv.end(), {"--lqr-catch", "--catch-rule", "level", "--catch-level", "2"});
  ASSERT_EQ(run_command(argv).exit_code, 0);
  const auto more = run_command({RDIP_BIN, "train", "--local", "--resume", "--run-dir", dir, "--steps", "800"});
  ASSERT_EQ(more.exit_code, 0) << more.err;
  EXPECT_NE(more.out.find("done after 800 steps"), std::string::npos) << more.out;
}

// A run started with relative paths (--run-dir, --params) resumes from any directory, the run
// directory the one given now; a local run does not resume on the plane.
TEST(TrainCli, ResumeTakesTheRunDirectoryGivenNow) {
  const std::string base = fresh_dir("where");
  fs::create_directories(base + "/a");
  fs::create_directories(base + "/b");
  std::ofstream(base + "/a/p.yaml") << "M1: 0.1\n";
  auto in = [](const std::string& dir, std::vector<std::string> argv) {
    std::string cmd = "cd '" + dir + "' && exec";
    for (const auto& a : argv) cmd += " '" + a + "'";
    return run_command({"/bin/bash", "-c", cmd});
  };
  auto argv = small_run("rp", "600");
  ASSERT_EQ(in(base + "/b", argv).exit_code, 0);
  argv.insert(argv.end(), {"--params", "p.yaml"});
  ASSERT_EQ(in(base + "/a", argv).exit_code, 0);
  const std::string other = test::read_file(base + "/b/rp/progress.csv");
  const auto more = in(base + "/b", {RDIP_BIN, "train", "--resume", "--run-dir", base + "/a/rp", "--steps", "800"});
  ASSERT_EQ(more.exit_code, 0) << more.err;
  EXPECT_NE(more.out.find("done after 800 steps"), std::string::npos) << more.out;
  EXPECT_EQ(test::read_file(base + "/b/rp/progress.csv"), other);  // the other run is untouched
  EXPECT_NE(test::read_file(base + "/a/rp/train_args.txt").find(base + "/a/p.yaml\n"), std::string::npos);
  const auto plane = run_command({RDIP_BIN, "train", "--resume", "--workers", "2", "--run-dir", base + "/a/rp"});
  EXPECT_EQ(plane.exit_code, 2);
  EXPECT_NE(plane.err.find("trains with --local, not --workers N"), std::string::npos) << plane.err;
}

TEST(TrainCli, SigtermCheckpointsAndResumeContinues) {
  const std::string dir = fresh_dir("sigterm");
  const std::string out = testing::TempDir() + "train_cli_sigterm.out";
  auto argv_s = small_run(dir, "100000000");
  std::vector<char*> argv;
  for (auto& s : argv_s) argv.push_back(s.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  pid_t pid;
  ASSERT_EQ(posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&fa);
  // Wait until it is learning (a progress row past learning_starts), at most 60 s.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  bool learning = false;
  while (!learning && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    std::ifstream in(out);
    std::string s((std::istreambuf_iterator<char>(in)), {});
    learning = s.find("updates 0 ") == std::string::npos && s.find("updates ") != std::string::npos;
  }
  kill(pid, SIGTERM);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(learning) << "no learning progress within 60 s";
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 0);
  std::ifstream in(out);
  const std::string text((std::istreambuf_iterator<char>(in)), {});
  EXPECT_NE(text.find("stopped after"), std::string::npos) << text;
  EXPECT_TRUE(fs::exists(fs::path(dir) / "agent.ckpt"));
  const auto more = run_command({RDIP_BIN, "train", "--local", "--resume", "--run-dir", dir, "--steps", "20000"});
  ASSERT_EQ(more.exit_code, 0) << more.err;
  EXPECT_NE(more.out.find("done after 20000 steps"), std::string::npos) << more.out;
}

// --prioritized and its options are saved with the run: --resume continues it exactly (the
// resumed agent equals the uninterrupted one byte for byte) and refuses to change them.
TEST(TrainCli, PrioritizedRunResumesWithItsOptionsExactly) {
  auto run = [](const std::string& dir, const std::string& steps) {
    auto argv = small_run(dir, steps);
    argv.insert(argv.end(), {"--prioritized", "--per-alpha", "0.7", "--per-beta", "0.5", "--per-beta-updates", "300",
                             "--per-eps", "1e-4"});
    return argv;
  };
  const std::string straight = fresh_dir("per_straight"), split = fresh_dir("per_split");
  auto r = run_command(run(straight, "2000"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_command(run(split, "1000"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_command({RDIP_BIN, "train", "--local", "--resume", "--run-dir", split, "--per-alpha", "0.5"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--per-alpha"), std::string::npos) << r.err;
  r = run_command({RDIP_BIN, "train", "--local", "--resume", "--run-dir", split, "--steps", "2000"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("done after 2000 steps"), std::string::npos) << r.out;
  auto bytes = [](const std::string& dir) {
    std::ifstream in(fs::path(dir) / "agent.ckpt", std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), {});
  };
  EXPECT_FALSE(bytes(straight).empty());
  EXPECT_TRUE(bytes(straight) == bytes(split)) << "the resumed prioritized run differs from the uninterrupted one";
}

// --update-threads: the critics of each update side by side. The run is the same byte for byte
// on one thread or two, and the count may change on a resume (2 threads, then 1, against 1).
TEST(TrainCli, UpdateThreadsGiveTheSameRunAndMayChangeOnResume) {
  const std::string one = fresh_dir("threads_one"), two = fresh_dir("threads_two");
  const auto a = run_command(small_run(one, "2000"));
  ASSERT_EQ(a.exit_code, 0) << a.err;
  auto first = small_run(two, "1000");
  first.insert(first.end(), {"--update-threads", "2"});
  const auto b = run_command(first);
  ASSERT_EQ(b.exit_code, 0) << b.err;
  const auto c = run_command({RDIP_BIN, "train", "--local", "--resume", "--run-dir", two, "--steps", "2000",
                              "--update-threads", "1"});
  ASSERT_EQ(c.exit_code, 0) << c.err;
  const std::string ckpt_one = test::read_file(one + "/agent.ckpt"), ckpt_two = test::read_file(two + "/agent.ckpt");
  ASSERT_FALSE(ckpt_one.empty());
  EXPECT_TRUE(ckpt_one == ckpt_two) << "the agents of the two runs differ";
  // And the comparison can fail: a run of 1000 steps more is another agent.
  const auto d = run_command({RDIP_BIN, "train", "--local", "--resume", "--run-dir", two, "--steps", "3000"});
  ASSERT_EQ(d.exit_code, 0) << d.err;
  EXPECT_FALSE(ckpt_one == test::read_file(two + "/agent.ckpt"));
}

TEST(TrainCli, BadInputIsOneLineAndExitTwo) {
  const std::string dir = fresh_dir("bad");
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--run-dir", dir}, "give --local"},
      {{"--local", "--workers", "4", "--run-dir", dir}, "give --local"},
      {{"--workers", "-2", "--run-dir", dir}, "--workers must be >= 1, got -2"},
      {{"--workers", "4", "--run-dir", dir, "--batch", "5000"}, "SampleBatch bound"},
      {{"--local"}, "--run-dir is required"},
      {{"--local", "--run-dir", dir, "--envs", "0"}, "--envs: must be in [1, 4096], got 0"},
      {{"--local", "--run-dir", dir, "--update-threads", "0"}, "--update-threads: must be in [1, 64], got 0"},
      {{"--local", "--run-dir", dir, "--gamma", "1.5"}, "--gamma: must be in (0, 1), got 1.5"},
      {{"--local", "--run-dir", dir, "--ep-encoding", "binary"}, "--ep-encoding"},
      {{"--local", "--run-dir", dir, "--set", "M1=-1"}, "M1 must be > 0"},
      {{"--local", "--run-dir", dir, "--actor-hidden", "256,x"}, "--actor-hidden"},
      {{"--local", "--resume", "--run-dir", dir}, "nothing to resume"},
      {{"--local", "--run-dir", dir, "--prioritized", "--per-alpha", "2"}, "--per-alpha: must be in [0, 1], got 2"},
      {{"--local", "--run-dir", dir, "--prioritized", "--per-eps", "0"}, "--per-eps: must be a number > 0, got 0"},
      {{"--local", "--run-dir", dir, "--prioritized", "--per-beta-updates", "0"}, "--per-beta-updates: must be a finite number >= 1, got 0"},
      {{"--local", "--run-dir", dir, "--per-alpha", "0.5"}, "--per-alpha takes effect only with --prioritized"},
      {{"--local", "--run-dir", dir, "--start-at-target", "0.6", "--start-at-equilibrium", "0.6"},
       "--start-at-equilibrium (0.6) + --start-at-target (0.6) must be at most 1"},
      {{"--local", "--run-dir", dir, "--init-from", dir + "_none"}, "init_from: no agent checkpoint at"},
      {{"--workers", "1", "--run-dir", dir, "--init-from", "."}, "--init-from is available with --local only"},
      {{"--local", "--run-dir", dir, "--fixed-target", "4"}, "--fixed-target: must be in [-1, 3], got 4"},
      {{"--local", "--run-dir", dir, "--target-entropy", "low"}, "--target-entropy: must be a number or auto, got 'low'"},
      {{"--local", "--run-dir", dir, "--latency-ms", "12"}, "--latency-ms must be in [0, 9] (within the 10 ms agent step), got 12"},
      {{"--local", "--run-dir", dir, "--rates", "difference"}, "--rates difference needs --encoders"},
      {{"--workers", "1", "--run-dir", dir, "--encoders", "--rates", "kalman"}, "--rates: unknown rate estimate"},
      {{"--workers", "1", "--run-dir", dir, "--participant-profile", "no_such_profile"}, "no participant profile 'no_such_profile'"},
      {{"--local", "--run-dir", dir, "--participant-profile", "rdip_participant_network"},
       "--participant-profile takes effect only with --workers"},
      {{"--local", "--run-dir", dir, "--param-spread", "1.5"}, "--param-spread: must be in [0, 1), got 1.5"},
      {{"--local", "--run-dir", dir, "--lqr-catch", "--catch-rate", "0"}, "--catch-rate: must be in (0, 1000), got 0"},
      {{"--local", "--run-dir", dir, "--lqr-catch", "--catch-rule", "round"}, "--catch-rule"},
      {{"--local", "--run-dir", dir, "--catch-level", "3"}, "--catch-level takes effect only with --lqr-catch"},
      {{"--local", "--run-dir", dir, "--lqr-catch", "--catch-level", "-1"}, "--catch-level: must be in (0, 1000000), got -1"},
      {{"--local", "--run-dir", dir, "--actor-lr", "-1"}, "--actor-lr: must be a finite number >= 0, got -1"},
      {{"--local", "--run-dir", dir, "--fixed-alpha", "--target-entropy", "-2"},
       "--target-entropy does nothing with --fixed-alpha"},
      {{"--local", "--run-dir", dir, "--target-start-angle", "0.1"}, "--target-start-angle takes effect only with --start-at-target"},
      {{"--local", "--run-dir", dir, "--init-log-std", "-1"}, "--init-log-std takes effect only with --init-from"},
      {{"--local", "--run-dir", dir, "--domain", "7"}, "--domain takes effect only with --workers"},
      {{"--local", "--run-dir", dir, "--publish-every", "5"}, "--publish-every takes effect only with --workers"},
      // Each value is refused naming its flag; one option against another names both.
      {{"--local", "--run-dir", dir, "--lr", "0"}, "--lr: must be a number > 0, got 0"},
      {{"--local", "--run-dir", dir, "--lr", "1e-50"}, "--lr: must be a number > 0, got 1e-50 (0 as a float)"},
      {{"--local", "--run-dir", dir, "--tau", "nan"}, "--tau: must be in (0, 1], got nan"},
      {{"--local", "--run-dir", dir, "--updates-per-step", "65"}, "--updates-per-step: must be in (0, 64], got 65"},
      {{"--local", "--run-dir", dir, "--critic-hidden", "256,0"}, "--critic-hidden: must be in [1, 4096], got 0"},
      {{"--local", "--run-dir", dir, "--learning-starts", "-5"}, "--learning-starts: must be a whole number >= 0, got -5"},
      {{"--local", "--run-dir", dir, "--checkpoint-every", "0"}, "--checkpoint-every: must be a number > 0 (or inf), got 0"},
      {{"--local", "--run-dir", dir, "--drop", "25"}, "--drop (25) must be less than --quantiles (25)"},
      {{"--local", "--run-dir", dir, "--buffer", "100"}, "--buffer (100) must be at least --batch (256)"},
      {{"--local", "--run-dir", dir, "--prioritized", "--demos", dir + "_none.demos"},
       "--demos are mixed into uniform replay only, not with --prioritized"},
      {{"--workers", "1", "--run-dir", dir, "--domain", "233"}, "--domain: must be in [0, 232], got 233"},
      {{"--workers", "1", "--run-dir", dir, "--discovery-server", "foo"}, "--discovery-server: must be IPV4:PORT"},
  };
  for (const auto& [args, text] : cases) {
    std::vector<std::string> argv{RDIP_BIN, "train"};
    argv.insert(argv.end(), args.begin(), args.end());
    const auto r = run_command(argv);
    EXPECT_EQ(r.exit_code, 2) << text;
    const auto lines = split_lines(r.err);
    ASSERT_EQ(lines.size(), 1u) << r.err;
    EXPECT_NE(lines[0].find(text), std::string::npos) << lines[0];
    EXPECT_FALSE(fs::exists(fs::path(dir) / "agent.ckpt")) << text;
    EXPECT_FALSE(fs::exists(fs::path(dir) / "train_args.txt")) << text;  // nothing left to refuse the next try
  }
}

// The options the plane cannot take are refused with --workers in one line that names the option
// and says why; the TQC options that once were --local's (--actor-lr, --fixed-alpha,
// --initial-alpha, --target-entropy) reach the learner now (plane_argv_test.cpp) and
// --fixed-target the workers (cli/env_options.h), so they pass to the plane's own checks (here
// the SampleBatch bound, so that no plane starts).
TEST(TrainCli, LocalOnlyOptionsAreRefusedOnThePlaneSayingWhy) {
  const std::string dir = fresh_dir("local_only");
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"--init-from", dir + "_none"}, "--init-from is available with --local only: the plane's learner starts from a fresh agent"},
      {{"--actor-freeze", "10"}, "--actor-freeze is available with --local only: it goes with --init-from"},
      {{"--demos", dir + "_none.demos"}, "--demos is available with --local only: the plane's replay buffer holds only the workers'"},
      {{"--actor-lr", "1e-4", "--fixed-alpha", "--initial-alpha", "0.1", "--batch", "5000"}, "SampleBatch bound"},
      {{"--fixed-target", "2", "--batch", "5000"}, "SampleBatch bound"},  // the workers take it (cli/env_options.h)
      {{"--target-entropy", "-0.5", "--batch", "5000"}, "SampleBatch bound"},
  };
  for (const auto& [args, text] : cases) {
    std::vector<std::string> argv{RDIP_BIN, "train", "--workers", "1", "--run-dir", dir};
    argv.insert(argv.end(), args.begin(), args.end());
    const auto r = run_command(argv);
    EXPECT_EQ(r.exit_code, 2) << text;
    const auto lines = split_lines(r.err);
    ASSERT_EQ(lines.size(), 1u) << r.err;
    EXPECT_EQ(lines[0].rfind("rdip train: ", 0), 0u) << lines[0];
    EXPECT_NE(lines[0].find(text), std::string::npos) << lines[0];
    EXPECT_FALSE(fs::exists(fs::path(dir) / "train_args.txt")) << text;
  }
}

}  // namespace
}  // namespace rdip
