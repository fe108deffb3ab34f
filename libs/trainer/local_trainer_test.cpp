#include "trainer/local_trainer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <thread>

#include "core/binary_io.h"
#include "policy/policy.h"

namespace rdip::trainer {
namespace {

namespace fs = std::filesystem;

TrainConfig tiny(const std::string& name) {
  TrainConfig c;
  c.run_dir = testing::TempDir() + "trainer_" + name;
  fs::remove_all(c.run_dir);
  c.num_envs = 4;
  c.total_steps = 2000;
  c.learning_starts = 800;
  c.updates_per_step = 0.25;
  c.replay_capacity = 5000;
  c.tqc.actor_hidden = {32, 32};
  c.tqc.critic_hidden = {32, 32};
  c.tqc.batch_size = 32;
  c.env.seed = 4;
  c.env.episode_steps = 100;
  c.tqc.seed = 4;
  c.progress_every_s = 1e-3;
  return c;
}

LocalTrainer make(const TrainConfig& c, bool resume) {
  auto t = LocalTrainer::create(c, resume);
  EXPECT_TRUE(t.ok()) << (t.ok() ? "" : t.message());
  return std::move(t).value();
}

TEST(LocalTrainer, ShortRunWritesProgressCheckpointAndPolicy) {
  const TrainConfig c = tiny("short");
  LocalTrainer t = make(c, false);
  int rows = 0;
  auto sum = t.run([&](const ProgressRow&) { ++rows; });
  ASSERT_TRUE(sum.ok()) << sum.message();
  EXPECT_EQ(sum->steps, 2000);
  // 0.25 updates per transition from the step at which learning_starts transitions are stored.
  EXPECT_EQ(sum->updates, (2000 - 800) / 4 + 1);
  EXPECT_EQ(sum->episodes, 2000 / 100);
  EXPECT_FALSE(sum->stopped_early);
  EXPECT_GT(rows, 0);
  for (const char* f : {"agent.ckpt", "trainer.state", "policy.rdpol", "progress.csv"})
    EXPECT_TRUE(fs::exists(fs::path(c.run_dir) / f)) << f;
  auto policy = policy::Policy::load((fs::path(c.run_dir) / "policy.rdpol").string());
  ASSERT_TRUE(policy.ok()) << policy.message();
  EXPECT_EQ(policy->obs_size(), 10);
  std::ifstream csv(fs::path(c.run_dir) / "progress.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, ProgressRow::csv_header());
  // Every checkpoint's policy is kept under its update count; the last is policy.rdpol.
  auto last = read_file((fs::path(c.run_dir) / "policies" / "policy-000000301.rdpol").string());
  auto current = read_file((fs::path(c.run_dir) / "policy.rdpol").string());
  ASSERT_TRUE(last.ok()) << last.message();
  ASSERT_TRUE(current.ok());
  EXPECT_TRUE(*last == *current);
}

// A new run started from another run's agent acts with that agent's policy and continues its
// update count; a missing or mismatching source is refused before anything is written.
TEST(LocalTrainer, InitFromStartsWithTheOtherRunsAgent) {
  const TrainConfig source = tiny("init_source");
  ASSERT_TRUE(make(source, false).run().ok());
  TrainConfig c = tiny("init_target");
  c.init_from = source.run_dir;
  c.total_steps = 400;  // below learning_starts: no update, so the policy is the source's
  c.env.episode_steps = 50;
  auto sum = make(c, false).run();
  ASSERT_TRUE(sum.ok()) << sum.message();
  EXPECT_EQ(sum->updates, (2000 - 800) / 4 + 1);
  auto a = policy::Policy::load((fs::path(source.run_dir) / "policy.rdpol").string());
  auto b = policy::Policy::load((fs::path(c.run_dir) / "policy.rdpol").string());
  ASSERT_TRUE(a.ok() && b.ok());
  std::vector<float> obs(100), ua(10), ub(10), uf(10);
  for (int j = 0; j < 100; ++j) obs[j] = std::sin(0.7f * j);
  a->act(obs.data(), 10, ua.data());
  b->act(obs.data(), 10, ub.data());
  EXPECT_EQ(ua, ub);
  TrainConfig fresh = tiny("init_fresh");
  fresh.total_steps = 400;
  ASSERT_TRUE(make(fresh, false).run().ok());
  auto f = policy::Policy::load((fs::path(fresh.run_dir) / "policy.rdpol").string());
  ASSERT_TRUE(f.ok());
  f->act(obs.data(), 10, uf.data());
  EXPECT_NE(ua, uf) << "the comparison cannot tell agents apart";

  TrainConfig missing = tiny("init_missing");
  missing.init_from = testing::TempDir() + "no_such_run";
  auto m = LocalTrainer::create(missing, false);
  ASSERT_FALSE(m.ok());
  EXPECT_NE(m.message().find("init_from"), std::string::npos) << m.message();
  TrainConfig other = tiny("init_other");
  other.init_from = source.run_dir;
  other.tqc.critic_hidden = {16};
  auto o = LocalTrainer::create(other, false);
  ASSERT_FALSE(o.ok());
  EXPECT_NE(o.message().find("shape"), std::string::npos) << o.message();
}

// A run started from an exported policy: the actor is the policy's, the critics fresh; while
// the actor is frozen the updates train the critics only, so the exported policy is unchanged,
// and after the freeze the actor learns.
TEST(LocalTrainer, InitFromAPolicyFileTrainsFreshCriticsFirst) {
  const TrainConfig source = tiny("policy_source");
  ASSERT_TRUE(make(source, false).run().ok());
  const std::string file = (fs::path(source.run_dir) / "policy.rdpol").string();
  TrainConfig c = tiny("policy_target");
  c.init_from = file;
  c.actor_freeze = 1'000'000;
  c.tqc.initial_alpha = 0.01f;
  std::vector<ProgressRow> rows;
  auto sum = make(c, false).run([&](const ProgressRow& r) { rows.push_back(r); });
  ASSERT_TRUE(sum.ok()) << sum.message();
  // The critics learn and alpha stays where it started.
  int learning = 0;
  for (const ProgressRow& r : rows)
    if (r.updates > 0) {
      ++learning;
      EXPECT_FLOAT_EQ(r.alpha, 0.01f) << r.updates;
      EXPECT_GT(r.critic_loss, 0.0f) << r.updates;
    }
  EXPECT_GT(learning, 0);
  EXPECT_EQ(sum->updates, (2000 - 800) / 4 + 1);  // a fresh agent's count, all of them critic-only
  auto a = read_file(file);
  auto b = policy::Policy::load((fs::path(c.run_dir) / "policy.rdpol").string());
  auto src = policy::Policy::load(file);
  ASSERT_TRUE(a.ok() && b.ok() && src.ok());
  EXPECT_EQ(b->mlp().params(), src->mlp().params());
  // After the freeze the actor follows the critics.
  TrainConfig thawed = c;
  thawed.run_dir = testing::TempDir() + "trainer_policy_thawed";
  fs::remove_all(thawed.run_dir);
  thawed.actor_freeze = 100;
  ASSERT_TRUE(make(thawed, false).run().ok());
  auto t = policy::Policy::load((fs::path(thawed.run_dir) / "policy.rdpol").string());
  ASSERT_TRUE(t.ok());
  EXPECT_NE(t->mlp().params(), src->mlp().params()) << "after the freeze the actor should learn";

  // A policy of other layer sizes, or of another observation, is refused naming what differs.
  TrainConfig wide = tiny("policy_wide");
  wide.init_from = file;
  wide.tqc.actor_hidden = {64, 64};
  auto w = LocalTrainer::create(wide, false);
  ASSERT_FALSE(w.ok());
  EXPECT_NE(w.message().find("10-32-32-1 do not fit the actor's 10-64-64-2"), std::string::npos) << w.message();
  TrainConfig onehot = tiny("policy_onehot");
  onehot.init_from = file;
  onehot.env.ep_encoding = policy::EpEncoding::kOneHot;
  auto h = LocalTrainer::create(onehot, false);
  ASSERT_FALSE(h.ok());
  EXPECT_NE(h.message().find("observes or acts otherwise"), std::string::npos) << h.message();
  TrainConfig bad = tiny("policy_bad");
  bad.actor_freeze = -1;
  auto neg = LocalTrainer::create(bad, false);
  ASSERT_FALSE(neg.ok());
  EXPECT_NE(neg.message().find("actor_freeze must be >= 0"), std::string::npos) << neg.message();
  // From a checkpoint (whose agent counts on from its own updates) the freeze is refused.
  bad.actor_freeze = 100;
  bad.init_from = source.run_dir;
  auto ckpt = LocalTrainer::create(bad, false);
  ASSERT_FALSE(ckpt.ok());
  EXPECT_NE(ckpt.message().find("actor_freeze is for a run started from a policy file"), std::string::npos)
      << ckpt.message();
}

// Stopping at 1000 steps and resuming to 2000 gives the same agent, byte for byte, as 2000 at once.
TEST(LocalTrainer, ResumeContinuesExactly) {
  const TrainConfig straight = tiny("straight");
  ASSERT_TRUE(make(straight, false).run().ok());

  TrainConfig split = tiny("split");
  split.total_steps = 1000;
  ASSERT_TRUE(make(split, false).run().ok());
  // As a run from before the bc_error column wrote it: the resumed run keeps those columns.
  const fs::path csv_path = fs::path(split.run_dir) / "progress.csv";
  std::vector<std::string> rows;
  {
    std::ifstream in(csv_path);
    for (std::string line; std::getline(in, line);) rows.push_back(line.substr(0, line.rfind(',')));
  }
  ASSERT_EQ(rows.at(0), ProgressRow::csv_header_without_bc());
  {
    std::ofstream out(csv_path);
    for (const auto& r : rows) out << r << "\n";
  }
  split.total_steps = 2000;
  auto resumed = make(split, true).run();
  ASSERT_TRUE(resumed.ok()) << resumed.message();
  EXPECT_EQ(resumed->steps, 2000);
  std::ifstream in(csv_path);
  std::size_t lines = 0;
  for (std::string line; std::getline(in, line); ++lines)
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), 12) << line;
  EXPECT_GT(lines, rows.size());

  auto a = read_file((fs::path(straight.run_dir) / "agent.ckpt").string());
  auto b = read_file((fs::path(split.run_dir) / "agent.ckpt").string());
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_TRUE(*a == *b) << "resumed run's agent differs from the uninterrupted run's";
}

// With the catch in the loop and the split mid-episode, the resumed run is still the
// uninterrupted one (the switches are in trainer.state 3; BatchCatch.RestoredSwitchesKeep...
// shows what their loss would change).
TEST(LocalTrainer, LqrCatchResumeMidEpisodeContinuesExactly) {
  auto catching = [](const std::string& name) {
    TrainConfig c = tiny(name);
    c.lqr_catch = true;
    c.env.episode_steps = 400;  // the split at 1000 transitions is 250 steps into each episode
    c.env.start.at_target = 1.0;
    c.env.ep_encoding = policy::EpEncoding::kOneHot;
    return c;
  };
  const TrainConfig straight = catching("catch_straight");
  ASSERT_TRUE(make(straight, false).run().ok());
  TrainConfig split = catching("catch_split");
  split.total_steps = 1000;
  ASSERT_TRUE(make(split, false).run().ok());
  split.total_steps = 2000;
  ASSERT_TRUE(make(split, true).run().ok());
  auto a = read_file((fs::path(straight.run_dir) / "agent.ckpt").string());
  auto b = read_file((fs::path(split.run_dir) / "agent.ckpt").string());
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_TRUE(*a == *b) << "resumed run with the catch differs from the uninterrupted run";
}

// A checkpoint a crash interrupted: before the pair's renames the last pair stands (the new
// files are dropped); between them the new trainer.state.next goes with the new agent.ckpt. In
// both the resumed run is the uninterrupted one.
TEST(LocalTrainer, ResumeAfterACrashInACheckpointKeepsAWholePair) {
  const TrainConfig straight = tiny("crash_straight");
  ASSERT_TRUE(make(straight, false).run().ok());
  const auto want = read_file((fs::path(straight.run_dir) / "agent.ckpt").string());
  ASSERT_TRUE(want.ok());
  for (bool between : {false, true}) {
    TrainConfig split = tiny(between ? "crash_between" : "crash_before");
    split.total_steps = 1000;
    ASSERT_TRUE(make(split, false).run().ok());
    const fs::path dir(split.run_dir);
    if (between) {  // the agent renamed, its state not yet: trainer.state is an older one's
      fs::rename(dir / "trainer.state", dir / "trainer.state.next");
      std::ofstream(dir / "trainer.state") << "an older state";
    } else {  // the new pair half written
      std::ofstream(dir / "agent.ckpt.next") << "half";
      std::ofstream(dir / "trainer.state.next") << "half";
    }
    split.total_steps = 2000;
    LocalTrainer trainer = make(split, true);
    EXPECT_FALSE(fs::exists(dir / "agent.ckpt.next"));  // put right by the resume, before any checkpoint
    EXPECT_FALSE(fs::exists(dir / "trainer.state.next"));
    auto resumed = trainer.run();
    ASSERT_TRUE(resumed.ok()) << resumed.message();
    const auto got = read_file((dir / "agent.ckpt").string());
    ASSERT_TRUE(got.ok());
    EXPECT_TRUE(*got == *want) << (between ? "between" : "before") << ": not the uninterrupted run's agent";
  }
}

// The same with prioritized replay: the priorities travel in trainer.state, so the resumed run
// samples exactly as the uninterrupted one; and prioritized sampling does change the run.
TEST(LocalTrainer, PrioritizedResumeContinuesExactly) {
  auto prioritized = [](const std::string& name) {
    TrainConfig c = tiny(name);
    c.per.enabled = true;
    c.per.beta_updates = 200;  // beta reaches 1 within the run
    return c;
  };
  const TrainConfig straight = prioritized("per_straight");
  ASSERT_TRUE(make(straight, false).run().ok());

  TrainConfig split = prioritized("per_split");
  split.total_steps = 1000;
  ASSERT_TRUE(make(split, false).run().ok());
  split.total_steps = 2000;
  auto resumed = make(split, true).run();
  ASSERT_TRUE(resumed.ok()) << resumed.message();
  EXPECT_EQ(resumed->updates, (2000 - 800) / 4 + 1);

  auto a = read_file((fs::path(straight.run_dir) / "agent.ckpt").string());
  auto b = read_file((fs::path(split.run_dir) / "agent.ckpt").string());
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_TRUE(*a == *b) << "resumed prioritized run's agent differs from the uninterrupted run's";
  const TrainConfig u = tiny("per_uniform");
  ASSERT_TRUE(make(u, false).run().ok());
  auto uniform = read_file((fs::path(u.run_dir) / "agent.ckpt").string());
  ASSERT_TRUE(uniform.ok());
  EXPECT_FALSE(*a == *uniform) << "prioritized and uniform runs gave the same agent";
}

// A stop from another thread (a signal) lands wherever the run is, inside a step's updates too;
// the run ends after that step's updates, so the resumed run is still the uninterrupted one.
TEST(LocalTrainer, ResumeAfterAStopFromAnotherThreadContinuesExactly) {
  TrainConfig straight = tiny("stop_straight");
  straight.updates_per_step = 4;
  ASSERT_TRUE(make(straight, false).run().ok());
  TrainConfig split = tiny("stop_split");
  split.updates_per_step = 4;
  {
    LocalTrainer t = make(split, false);
    std::thread stopper([&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
      t.stop();
    });
    auto first = t.run();
    stopper.join();
    ASSERT_TRUE(first.ok()) << first.message();
    if (!first->stopped_early) GTEST_SKIP() << "the run ended before the stop (a fast machine)";
  }
  auto resumed = make(split, true).run();
  ASSERT_TRUE(resumed.ok()) << resumed.message();
  const auto a = read_file((fs::path(straight.run_dir) / "agent.ckpt").string());
  const auto b = read_file((fs::path(split.run_dir) / "agent.ckpt").string());
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_TRUE(*a == *b) << "the run resumed after a stop differs from the uninterrupted one";
}

TEST(LocalTrainer, StopCheckpointsAndReportsEarlyStop) {
  TrainConfig c = tiny("stop");
  c.total_steps = 1'000'000;
  LocalTrainer t = make(c, false);
  auto sum = t.run([&](const ProgressRow& row) { if (row.steps >= 1200) t.stop(); });
  ASSERT_TRUE(sum.ok()) << sum.message();
  EXPECT_TRUE(sum->stopped_early);
  EXPECT_LT(sum->steps, 1'000'000);
  EXPECT_TRUE(fs::exists(fs::path(c.run_dir) / "agent.ckpt"));
}

TEST(LocalTrainer, RefusesToOverwriteARunOrResumeNothing) {
  const TrainConfig c = tiny("guard");
  ASSERT_TRUE(make(c, false).run().ok());
  auto again = LocalTrainer::create(c, false);
  ASSERT_FALSE(again.ok());
  EXPECT_NE(again.message().find("already holds a run"), std::string::npos);
  TrainConfig empty = tiny("empty");
  auto nothing = LocalTrainer::create(empty, true);
  ASSERT_FALSE(nothing.ok());
  EXPECT_NE(nothing.message().find("nothing to resume"), std::string::npos);
  // Any file of a run counts (a progress.csv alone), and it stays as it was.
  TrainConfig foreign = tiny("foreign");
  fs::create_directories(foreign.run_dir);
  std::ofstream(fs::path(foreign.run_dir) / "progress.csv") << "my,own\n";
  auto refused = LocalTrainer::create(foreign, false);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.message().find("already holds a run ('" + foreign.run_dir + "/progress.csv'): one that never "
                                   "checkpointed (no agent.ckpt): remove its files or choose another"),
            std::string::npos)
      << refused.message();
  std::ifstream kept(fs::path(foreign.run_dir) / "progress.csv");
  EXPECT_EQ(std::string((std::istreambuf_iterator<char>(kept)), {}), "my,own\n");
  // A resume to no more steps than the run has is refused.
  auto done = LocalTrainer::create(c, true);
  ASSERT_FALSE(done.ok());
  EXPECT_NE(done.message().find("steps: give a total above it (--steps)"), std::string::npos) << done.message();
  TrainConfig other = c;
  other.tqc.critic_hidden = {16};
  auto mismatch = LocalTrainer::create(other, true);
  ASSERT_FALSE(mismatch.ok());
  EXPECT_NE(mismatch.message().find("shape"), std::string::npos) << mismatch.message();
}

TEST(LocalTrainer, InvalidConfigIsReportedBeforeAnythingStarts) {
  TrainConfig c = tiny("invalid");
  c.num_envs = 0;
  c.updates_per_step = -1;
  c.tqc.gamma = 2;
  c.per.enabled = true;
  c.per.alpha = 1.5;
  auto t = LocalTrainer::create(c, false);
  ASSERT_FALSE(t.ok());
  for (const char* s : {"num_envs", "updates_per_step", "gamma", "per_alpha"})
    EXPECT_NE(t.message().find(s), std::string::npos) << t.message();
  EXPECT_FALSE(fs::exists(fs::path(c.run_dir) / "agent.ckpt"));
}

// With the catch in the loop the LQR acts wherever its switch is on: episodes that start near
// EP3 (up-up) under uniformly random actions hold it; without, or with the catch for other
// targets only, the same episodes fall.
TEST(LocalTrainer, LqrCatchInTheLoopHoldsWhatRandomActionsDrop) {
  auto run = [](bool lqr_catch, std::vector<int> targets = {0, 1, 2, 3}) {
    TrainConfig c = tiny(lqr_catch ? "catch_on" + std::to_string(targets.size()) : "catch_off");
    c.catch_targets = targets;
    c.total_steps = 400;  // all below learning_starts: uniformly random actions
    c.env.fixed_target = 3;
    c.env.start.at_target = 1.0;
    c.env.start.target_angle = 0.05, c.env.start.target_rate = 0.05;
    c.lqr_catch = lqr_catch;
    auto sum = make(c, false).run();
    EXPECT_TRUE(sum.ok()) << sum.message();
    return sum.ok() ? sum->mean_return : NAN;
  };
  const double with = run(true), without = run(false), elsewhere = run(true, {1, 2});
  EXPECT_GT(with, 80.0);  // of 100 steps (~0.9 per step from the LQR)
  EXPECT_LT(without, 60.0);
  EXPECT_EQ(elsewhere, without);  // catch_targets without EP3: the same episodes as without the catch
  TrainConfig bad = tiny("catch_bad");
  bad.lqr_catch = true;
  bad.catch_options.catch_angle = -1;
  bad.catch_targets = {4};
  auto t = LocalTrainer::create(bad, false);
  ASSERT_FALSE(t.ok());
  EXPECT_NE(t.message().find("catch_angle"), std::string::npos) << t.message();
  EXPECT_NE(t.message().find("catch_targets must be EPs 0..3, got 4"), std::string::npos) << t.message();
}

}  // namespace
}  // namespace rdip::trainer
