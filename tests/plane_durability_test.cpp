// A killed service loses nothing (issue 27), with the real binaries: the replay buffer killed
// with SIGKILL at a random moment under full ingest restores every transition it acknowledged
// (its snapshot + its log), the workers send again what it had not, and in the end the buffer
// holds exactly what the workers sent, once; a worker killed inside `rdip train` resumes its
// counters and a restarted buffer its count, so every counter users watch only goes up.
// The learner killed is restarted from its checkpoint; a crash loop stops the run. Domains 160,
// 161 and 164.
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <thread>

#include "bus/bus.h"
#include "bus/plane.h"
#include "fastdds/trainPubSubTypes.h"
#include "rt_process.h"
#include "test_util/run_command.h"

namespace rdip {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using test::eventually;

std::string fresh_dir(const std::string& name) {
  const std::string d = testing::TempDir() + "plane_durability_buffer_" + name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// The number after `key` in `text` (its last occurrence), or -1.
long long number_after(const std::string& text, const std::string& key) {
  const auto at = text.rfind(key);
  return at == std::string::npos ? -1 : std::atoll(text.c_str() + at + key.size());
}

// The plane as a monitor sees it: the buffer's acknowledgements and everyone's statistics.
struct Watcher {
  bus::Participant p;
  bus::Reader<idl::InsertAck> acks;
  bus::Reader<idl::BufferStats> buffer;
  bus::Reader<idl::WorkerStats> workers;
  bus::Reader<idl::LearnerMetrics> learner;

  static Watcher connect(int domain) {
    bus::BusOptions o;
    o.domain_id = domain;
    o.name = "plane_durability_buffer_watcher";
    auto p = bus::Participant::create(o);
    EXPECT_TRUE(p.ok()) << p.message();
    namespace pl = bus::plane;
    auto a = p->reader<idl::InsertAck, idl::InsertAckPubSubType>(pl::kInsertAck, pl::kStatsReader);
    auto b = p->reader<idl::BufferStats, idl::BufferStatsPubSubType>(pl::kBufferStats, pl::kStatsReader);
    auto w = p->reader<idl::WorkerStats, idl::WorkerStatsPubSubType>(pl::kWorkerStats, pl::kStatsReader);
    auto l = p->reader<idl::LearnerMetrics, idl::LearnerMetricsPubSubType>(pl::kLearnerMetrics, pl::kStatsReader);
    EXPECT_TRUE(a.ok() && b.ok() && w.ok() && l.ok());
    return {std::move(*p), std::move(*a), std::move(*b), std::move(*w), std::move(*l)};
  }
};

std::vector<std::string> worker_argv(int domain, int k, int steps) {
  return {RDIP_WORKER, "--domain", std::to_string(domain), "--index", std::to_string(k), "--envs", "16",
          "--max-steps", std::to_string(steps), "--cvode-fraction", "0", "--actor-hidden", "16,16",
          "--stats-every", "0.2", "--ack-wait", "60"};
}

TEST(PlaneDurability, ABufferKilledUnderFullIngestLosesNoAcknowledgedTransition) {
  constexpr int kDomain = 160, kSteps = 300000;
  const std::string dir = fresh_dir("kill");
  const std::string snap = dir + "/buffer.snapshot";
  const std::vector<std::string> buffer_argv = {RDIP_BUFFER, "--domain", std::to_string(kDomain), "--capacity", "700000",
                                                "--snapshot", snap, "--snapshot-every", "1", "--stats-every", "0.1"};
  const unsigned seed = std::random_device{}();
  SCOPED_TRACE("kill moment seed " + std::to_string(seed));
  std::mt19937 rng(seed);

  Watcher watch = Watcher::connect(kDomain);
  auto buffer = std::make_unique<test::Process>(buffer_argv);
  test::Process w0(worker_argv(kDomain, 0, kSteps)), w1(worker_argv(kDomain, 1, kSteps));
  // The last acknowledgement of each worker by the buffer about to be killed.
  std::map<std::string, idl::InsertAck> acked;
  auto take_acks = [&](std::uint64_t epoch_or_0) {
    for (idl::InsertAck a; watch.acks.take(a);)
      if (epoch_or_0 == 0 || a.buffer_epoch() == epoch_or_0) acked[a.worker().to_string()] = a;
  };
  // A random moment of full ingest: when the buffer has acknowledged 20 to 70 % of what the
  // workers will send (a snapshot every second: after one or more, with a log beside it).
  const std::uint64_t kill_at = std::uniform_int_distribution<std::uint64_t>(2 * kSteps / 5, 7 * kSteps / 5)(rng);
  SCOPED_TRACE("killed at " + std::to_string(kill_at) + " transitions acknowledged");
  idl::BufferStats stats;
  ASSERT_TRUE(eventually([&] {
    for (idl::BufferStats s; watch.buffer.take(s);) stats = s;
    return stats.inserted() >= kill_at;
  }, 120s, 5ms)) << buffer->out() << buffer->err() << w0.out() << w0.err();
  take_acks(0);
  ASSERT_TRUE(w0.running() && w1.running()) << "the workers finished before the kill: " << w0.out() << w1.out();
  EXPECT_EQ(buffer->kill(), 128 + SIGKILL);
  take_acks(0);  // any written before the kill
  ASSERT_EQ(acked.size(), 2u);
  const std::uint64_t old_epoch = acked.begin()->second.buffer_epoch();
  std::uint64_t acked_total = 0;
  for (const auto& [w, a] : acked) {
    EXPECT_EQ(a.buffer_epoch(), old_epoch);
    EXPECT_TRUE(a.durable());
    EXPECT_GT(a.transitions(), 0u) << w;
    acked_total += a.transitions();
  }

  // The new buffer restores at least everything acknowledged, per worker and in all.
  buffer = std::make_unique<test::Process>(buffer_argv);
  ASSERT_TRUE(eventually([&] { return buffer->out().find("restored ") != std::string::npos; }, 30s)) << buffer->out() << buffer->err();
  const long long restored = number_after(buffer->out(), "transitions (");
  EXPECT_GE(restored, static_cast<long long>(acked_total)) << buffer->out();
  std::map<std::string, std::uint64_t> before;
  for (const auto& [w, a] : acked) before[w] = a.transitions();
  acked.clear();
  ASSERT_TRUE(eventually([&] {
    for (idl::InsertAck a; watch.acks.take(a);)
      if (a.buffer_epoch() != old_epoch && !acked.count(a.worker().to_string())) acked[a.worker().to_string()] = a;
    return acked.size() == 2;
  }, 30s));
  for (const auto& [w, a] : acked) EXPECT_GE(a.transitions(), before[w]) << w << ": the restarted buffer's first acknowledgement";

  // The workers send again what was lost and finish: the buffer holds exactly what they sent.
  ASSERT_EQ(w0.wait(240), 0) << w0.out() << w0.err();
  ASSERT_EQ(w1.wait(240), 0) << w1.out() << w1.err();
  long long sent = 0;
  for (const test::Process* w : {&w0, &w1}) {
    const std::string out = w->out();
    EXPECT_NE(out.find("all acknowledged durable"), std::string::npos) << out;
    const long long n = number_after(out, ": sent ");
    EXPECT_GE(n, kSteps) << out;
    sent += n;
  }
  // A SIGKILL right after: the restart restores snapshot + log, exactly what was sent.
  EXPECT_EQ(buffer->kill(), 128 + SIGKILL);
  buffer = std::make_unique<test::Process>(buffer_argv);
  ASSERT_TRUE(eventually([&] { return buffer->out().find("restored ") != std::string::npos; }, 30s)) << buffer->out() << buffer->err();
  EXPECT_EQ(number_after(buffer->out(), "transitions ("), sent) << buffer->out();
  EXPECT_EQ(number_after(buffer->out(), "restored "), sent) << buffer->out();  // capacity 700 000 holds them all
  EXPECT_EQ(buffer->stop(30), 0) << buffer->err();
  EXPECT_NE(buffer->out().find("stopped: " + std::to_string(sent) + " stored, " + std::to_string(sent) + " inserted"),
            std::string::npos)
      << buffer->out();
  // The log since the last snapshot is all that is kept beside it (a snapshot write cut short by
  // a kill is removed by the next start).
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    EXPECT_TRUE(name == "buffer.snapshot" || name.rfind("buffer.snapshot.log.", 0) == 0) << name;
  }
}

// "NAME PID" lines of the launcher's RUN_DIR/plane.pids.
pid_t service_pid(const std::string& run_dir, const std::string& name) {
  std::istringstream in(test::read_file(run_dir + "/plane.pids"));
  std::string n;
  for (pid_t pid; in >> n >> pid;)
    if (n == name) return pid;
  return -1;
}

// Every counter a user watches, by publisher: each new value must be at least the last one.
struct Monotonic {
  std::map<std::string, std::uint64_t> last;
  std::vector<std::string> backwards;
  void see(const std::string& what, std::uint64_t v) {
    auto [it, fresh] = last.emplace(what, v);
    if (!fresh && v < it->second) backwards.push_back(what + ": " + std::to_string(it->second) + " -> " + std::to_string(v));
    it->second = std::max(it->second, v);
  }
  std::uint64_t operator[](const std::string& what) const { return last.count(what) ? last.at(what) : 0; }
};

std::vector<std::string> small_plane(const std::string& dir, int domain) {
  return {RDIP_BIN, "train", "--workers", "1", "--run-dir", dir, "--domain", std::to_string(domain),
          "--steps", "100000000", "--envs", "4", "--learning-starts", "500", "--batch", "32",
          "--actor-hidden", "32,32", "--critic-hidden", "32,32", "--buffer", "50000", "--episode-steps",
          "50", "--publish-every", "20", "--progress-every", "0.5", "--checkpoint-every", "1"};
}

TEST(PlaneDurability, KilledServicesInsideTrainKeepEveryCounterMonotonic) {
  constexpr int kDomain = 161;
  const std::string dir = fresh_dir("counters") + "/run";
  Watcher watch = Watcher::connect(kDomain);
  test::Process plane(small_plane(dir, kDomain));
  Monotonic seen;
  auto take = [&] {
    for (idl::WorkerStats w; watch.workers.take(w);) {
      seen.see("worker steps", w.steps());
      seen.see("worker episodes", w.episodes());
    }
    for (idl::BufferStats b; watch.buffer.take(b);) seen.see("buffer inserted", b.inserted());
  };
  auto grows = [&](const std::string& what, std::uint64_t by, std::chrono::seconds limit) {
    const std::uint64_t from = seen[what];
    return eventually([&] { take(); return seen[what] >= from + by; }, limit, 20ms);
  };
  ASSERT_TRUE(grows("worker episodes", 20, 120s)) << plane.out() << plane.err();
  ASSERT_TRUE(grows("buffer inserted", 1000, 60s)) << plane.out();

  // A worker killed: the launcher restarts it and it counts on from where it was.
  const pid_t w0 = service_pid(dir, "sim_worker/0");
  ASSERT_GT(w0, 0);
  ASSERT_EQ(::kill(w0, SIGKILL), 0);
  ASSERT_TRUE(eventually([&] { take(); const pid_t p = service_pid(dir, "sim_worker/0"); return p > 0 && p != w0; }, 30s));
  EXPECT_TRUE(grows("worker steps", 2000, 60s)) << plane.out();
  EXPECT_TRUE(grows("worker episodes", 10, 60s));
  // The buffer killed: its count of acknowledged transitions comes back whole and goes on.
  const pid_t b0 = service_pid(dir, "replay_buffer");
  ASSERT_GT(b0, 0);
  ASSERT_EQ(::kill(b0, SIGKILL), 0);
  ASSERT_TRUE(eventually([&] { take(); const pid_t p = service_pid(dir, "replay_buffer"); return p > 0 && p != b0; }, 30s));
  EXPECT_TRUE(grows("buffer inserted", 2000, 90s)) << plane.out();
  EXPECT_TRUE(seen.backwards.empty()) << seen.backwards.front();
  EXPECT_NE(plane.out().find("sim_worker/0 was killed by signal 9: restarting it"), std::string::npos) << plane.out();
  EXPECT_TRUE(fs::exists(dir + "/sim_worker_0.state"));
  EXPECT_EQ(plane.stop(120), 0) << plane.out() << plane.err();
}

// The learner killed: the launcher restarts it from its last checkpoint while the buffer and the
// worker go on, and it updates on from there; killed again and again (a crash loop), the run stops
// with what to do.
TEST(PlaneDurability, AKilledLearnerIsRestartedFromItsCheckpointAndACrashLoopStopsTheRun) {
  constexpr int kDomain = 164;
  const std::string dir = fresh_dir("learner") + "/run";
  Watcher watch = Watcher::connect(kDomain);
  test::Process plane(small_plane(dir, kDomain));
  std::uint64_t updates = 0, lowest = 0;  // lowest: since the last kill
  auto take = [&] {
    for (idl::LearnerMetrics m; watch.learner.take(m);) updates = m.updates(), lowest = std::min(lowest, updates);
  };
  ASSERT_TRUE(eventually([&] { take(); return updates >= 200 && fs::exists(dir + "/agent.ckpt"); }, 120s)) << plane.out();
  const std::string learner_log = dir + "/logs/learner.log";
  for (int death = 1; death <= 3; ++death) {
    const pid_t l = service_pid(dir, "learner");
    ASSERT_GT(l, 0);
    take();
    ASSERT_EQ(::kill(l, SIGKILL), 0);
    if (death == 3) break;
    const std::uint64_t before = updates;
    lowest = before;
    ASSERT_TRUE(eventually([&] { const pid_t p = service_pid(dir, "learner"); return p > 0 && p != l; }, 30s)) << plane.out();
    // Resumed from the checkpoint (at most a second of updates lost: a fresh learner would
    // report from 0) and updating on.
    ASSERT_TRUE(eventually([&] { take(); return updates > before + 50; }, 90s))
        << plane.out() << test::read_file(learner_log);
    EXPECT_GE(lowest, before / 2) << "the restarted learner did not resume from its checkpoint";
    EXPECT_NE(plane.out().find("learner was killed by signal 9: restarting it from its last checkpoint (restart " +
                               std::to_string(death) + ")"),
              std::string::npos)
        << plane.out();
  }
  EXPECT_EQ(plane.wait(120), 3) << plane.out() << plane.err();
  const std::string err = plane.err();
  EXPECT_NE(err.find("the learner was killed by signal 9 (3 deaths within 120 s): stopping the run. Its log is " +
                     learner_log + "; fix what it says, then continue with: rdip train --resume --run-dir " + dir),
            std::string::npos)
      << err;
  EXPECT_NE(err.find("the learner's last lines:\n    "), std::string::npos) << err;
}

}  // namespace
}  // namespace rdip
