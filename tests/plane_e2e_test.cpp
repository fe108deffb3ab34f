// The training plane end to end with the real binaries (issue 4): `rdip train --workers` runs
// buffer, learner and workers; transitions flow, the learner updates, workers act with new
// policy versions and `rdip monitor --once` sees all of it; a worker killed with SIGKILL is
// restarted while the learner goes on; a buffer killed with SIGKILL comes back with its snapshot;
// Ctrl-C checkpoints and --resume continues from the checkpoint. With --prioritized the learner
// sends priority updates the buffer applies. Config errors stop everything before it starts.
// The buffer and the learner against the test itself: plane_buffer_test.cpp. Domains 20, 22, 231.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "bus/bus.h"
#include "bus/plane.h"
#include "fastdds/trainPubSubTypes.h"
#include "plane_child.h"
#include "test_util/fastdds_shm.h"
#include "test_util/refused.h"
#include "test_util/run_command.h"

namespace rdip {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using test::Child;
using test::eventually;
using test::fresh_dir;
using test::read_file;
using test::run_command;

struct Seen {
  std::string kind, key;
  std::map<std::string, double> f;
};

std::vector<Seen> monitor_once(int domain) {
  const auto r = run_command({RDIP_BIN, "monitor", "--once", "--domain", std::to_string(domain), "--wait", "5"});
  std::vector<Seen> seen;
  for (const auto& line : test::split_lines(r.out)) {
    std::istringstream in(line);
    Seen s;
    in >> s.kind >> s.key;
    for (std::string kv; in >> kv;) {
      const auto eq = kv.find('=');
      if (eq != std::string::npos) s.f[kv.substr(0, eq)] = std::strtod(kv.c_str() + eq + 1, nullptr);
    }
    seen.push_back(s);
  }
  return seen;
}

double field(const std::vector<Seen>& seen, const std::string& kind, const std::string& name) {
  for (const auto& s : seen)
    if (s.kind == kind && s.f.count(name)) return s.f.at(name);
  return -1;
}

pid_t pid_of(const std::string& run_dir, const std::string& name) {
  std::istringstream in(read_file(run_dir + "/plane.pids"));
  std::string n;
  pid_t pid;
  while (in >> n >> pid)
    if (n == name) return pid;
  return -1;
}

// The plane's processes use no Fast DDS shared memory (deploy/qos: UDP only; with Fast DDS 2.9's
// shared memory a buffer restarted after kill -9 could stay deaf for good): nothing of theirs is
// mapped from /dev/shm, and a SIGKILL leaves no port files of the test's domain behind (those
// there before the test started, another run's leftovers, are not the test's).
std::set<std::string> new_port_files(int domain, const std::set<std::string>& before) {
  std::set<std::string> found;
  for (const auto& f : test::fastdds_port_files(domain))
    if (!before.count(f)) found.insert(f);
  return found;
}

std::vector<std::string> plane_run(const std::string& dir, int domain, const std::string& steps) {
  return {RDIP_BIN, "train", "--workers", "2", "--run-dir", dir, "--domain", std::to_string(domain), "--steps", steps,
          "--envs", "4", "--learning-starts", "500", "--batch", "32", "--actor-hidden", "32,32", "--critic-hidden",
          "32,32", "--buffer", "20000", "--episode-steps", "100", "--publish-every", "20", "--progress-every", "0.5",
          "--checkpoint-every", "1"};
}

TEST(PlaneE2E, TrainsRestartsAndResumes) {
  constexpr int kDomain = 20;
  const std::string dir = fresh_dir("run");
  const auto port_files_before = test::fastdds_port_files(kDomain);
  Child plane(plane_run(dir, kDomain, "100000000"), testing::TempDir() + "plane_e2e_run.out");
  ASSERT_GT(plane.pid(), 0);

  // Transitions flow, the learner updates, both workers act with a published version.
  std::vector<Seen> seen;
  ASSERT_TRUE(eventually([&] {
    seen = monitor_once(kDomain);
    int acting = 0;
    for (const auto& s : seen)
      if (s.kind == "worker" && s.f.count("policy_version") && s.f.at("policy_version") >= 1) ++acting;
    return field(seen, "buffer", "inserted") > 500 && field(seen, "learner", "updates") > 0 && acting == 2;
  }, 90s)) << plane.output();
  EXPECT_GE(field(seen, "learner", "policy_version"), 1);
  // --csv records the same snapshot: a header and one row per publisher.
  // One snapshot can miss a publisher whose sample is still in flight on a loaded machine: take
  // snapshots until one has all four (bounded).
  const std::string csv = dir + "_monitor.csv";
  std::vector<std::string> rows;
  ASSERT_TRUE(eventually([&] {
    fs::remove(csv);
    const auto m = run_command({RDIP_BIN, "monitor", "--once", "--domain", std::to_string(kDomain), "--csv", csv});
    EXPECT_EQ(m.exit_code, 0) << m.err;
    rows = test::split_lines(read_file(csv));
    return rows.size() >= 5u;  // header, learner, buffer, two workers
  }, 30s)) << read_file(csv);
  EXPECT_EQ(rows[0].rfind("t_s,kind,key,steps,", 0), 0u) << rows[0];

  // kill -9 of a worker: the launcher restarts it, the learner keeps updating.
  const pid_t w0 = pid_of(dir, "sim_worker/0");
  ASSERT_GT(w0, 0);
  const double updates_before = field(seen, "learner", "updates");
  ASSERT_EQ(::kill(w0, SIGKILL), 0);
  EXPECT_TRUE(eventually([&] { return pid_of(dir, "sim_worker/0") > 0 && pid_of(dir, "sim_worker/0") != w0; }, 20s));
  EXPECT_TRUE(eventually([&] { return field(monitor_once(kDomain), "learner", "updates") > updates_before + 50; }, 30s));
  EXPECT_NE(plane.output().find("sim_worker/0 was killed by signal 9: restarting it"), std::string::npos) << plane.output();

  // kill -9 of the buffer once a snapshot exists: it is restarted and restores the snapshot.
  ASSERT_TRUE(eventually([&] { return fs::exists(dir + "/buffer.snapshot"); }, 20s));
  const pid_t b0 = pid_of(dir, "replay_buffer");
  ASSERT_EQ(::kill(b0, SIGKILL), 0);
  EXPECT_TRUE(eventually([&] { return read_file(dir + "/logs/replay_buffer.log").find("replay_buffer: restored ") != std::string::npos; }, 30s))
      << read_file(dir + "/logs/replay_buffer.log");
  std::vector<std::pair<std::string, pid_t>> plane_pids = {{"rdip train", plane.pid()}};
  for (const char* n : {"replay_buffer", "learner", "sim_worker/0", "sim_worker/1"}) plane_pids.push_back({n, pid_of(dir, n)});
  for (const auto& [n, pid] : plane_pids) {
    ASSERT_GT(pid, 0) << n;
    ASSERT_FALSE(read_file("/proc/" + std::to_string(pid) + "/maps").empty()) << n << ": its maps could not be read";
    const auto mapped = test::fastdds_shm_mapped_by(pid);
    EXPECT_TRUE(mapped.empty()) << n << " maps Fast DDS shared memory: " << *mapped.begin();
  }
  const double updates_mid = field(monitor_once(kDomain), "learner", "updates");
  // On failure: the launcher's progress lines (inserted, updates, workers) and the three logs show
  // which side stalled (seen once in CI on a loaded machine; recovery takes ~2 s alone).
  EXPECT_TRUE(eventually([&] { return field(monitor_once(kDomain), "learner", "updates") > updates_mid + 50; }, 60s))
      << "updates before: " << updates_mid << "\n" << plane.output() << "\n--- buffer\n"
      << read_file(dir + "/logs/replay_buffer.log") << "--- learner\n" << read_file(dir + "/logs/learner.log")
      << "--- sim_worker/0\n" << read_file(dir + "/logs/sim_worker_0.log") << "--- sim_worker/1\n"
      << read_file(dir + "/logs/sim_worker_1.log");

  // Ctrl-C: everything stops cleanly, with a checkpoint and a snapshot.
  plane.signal(SIGINT);
  ASSERT_EQ(plane.wait(120s), 0) << plane.output();
  EXPECT_NE(plane.output().find("stopped; continue with: rdip train --resume"), std::string::npos) << plane.output();
  for (const char* f : {"agent.ckpt", "learner.state", "policy.rdpol", "buffer.snapshot"}) EXPECT_TRUE(fs::exists(dir + "/" + f)) << f;
  const std::string learner_log = read_file(dir + "/logs/learner.log");
  const auto at = learner_log.rfind("learner: stopped: ");
  ASSERT_NE(at, std::string::npos) << learner_log;
  const long long stopped_updates = std::atoll(learner_log.c_str() + at + 18);
  EXPECT_GT(stopped_updates, 0);

  // --resume continues from the checkpoint (the update count goes on) and the buffer's
  // contents come back; a budget already reached ends the run after the first batch.
  const auto resumed = run_command({RDIP_BIN, "train", "--resume", "--run-dir", dir, "--steps", "1", "--progress-every", "0.5"});
  ASSERT_EQ(resumed.exit_code, 0) << resumed.out << resumed.err;
  EXPECT_NE(resumed.out.find("done: the learner reached"), std::string::npos) << resumed.out;
  const std::string log2 = read_file(dir + "/logs/learner.log");
  const auto done_at = log2.rfind("learner: done: ");
  ASSERT_NE(done_at, std::string::npos) << log2;
  EXPECT_GT(std::atoll(log2.c_str() + done_at + 15), stopped_updates);
  const auto left = new_port_files(kDomain, port_files_before);
  EXPECT_TRUE(left.empty()) << "left in /dev/shm: " << *left.begin();
}

// --prioritized: the launcher starts a prioritized buffer, whose batches carry ids and weights;
// the learner updates with them and sends the TD errors back, and the buffer applies them.
TEST(PlaneE2E, PrioritizedRunAppliesPriorityUpdates) {
  constexpr int kDomain = 22;
  const std::string dir = fresh_dir("prioritized");
  const auto port_files_before = test::fastdds_port_files(kDomain);
  std::vector<std::string> argv = plane_run(dir, kDomain, "100000000");
  argv[3] = "1";  // one worker
  // With domain randomisation and the deployed path in the workers' environments, too.
  argv.insert(argv.end(), {"--prioritized", "--per-beta-updates", "2000", "--param-spread", "0.1", "--encoders",
                           "--rates", "compensated", "--latency-ms", "1", "--start-at-target", "0.3",
                           // A real value below std::to_string's six decimals reaches the learner as
                           // given (it once became 0, and the learner refused it).
                           "--lr", "4e-7",
                           // The deployed controller in the loop, in the workers (as rdip train --local).
                           "--lqr-catch", "--catch-level", "3", "--catch-targets", "1,3"});
  Child plane(argv, testing::TempDir() + "plane_e2e_prioritized.out");
  ASSERT_GT(plane.pid(), 0);
  std::vector<Seen> seen;
  ASSERT_TRUE(eventually([&] {
    seen = monitor_once(kDomain);
    return field(seen, "learner", "updates") > 50 && field(seen, "buffer", "priorities_applied") > 0;
  }, 90s)) << plane.output();
  EXPECT_EQ(field(seen, "buffer", "prioritized"), 1);
  EXPECT_EQ(field(seen, "buffer", "priority_updates_refused"), 0);
  // Both go on: more updates, more priorities applied.
  const double updates = field(seen, "learner", "updates"), applied = field(seen, "buffer", "priorities_applied");
  EXPECT_TRUE(eventually([&] {
    seen = monitor_once(kDomain);
    return field(seen, "learner", "updates") > updates + 20 && field(seen, "buffer", "priorities_applied") > applied;
  }, 60s)) << plane.output();
  plane.signal(SIGINT);
  ASSERT_EQ(plane.wait(120s), 0) << plane.output();
  EXPECT_NE(read_file(dir + "/logs/replay_buffer.log").find("replay_buffer: priorities: "), std::string::npos)
      << read_file(dir + "/logs/replay_buffer.log");
  EXPECT_NE(read_file(dir + "/train_args.txt").find("--prioritized"), std::string::npos);  // kept for --resume
  EXPECT_NE(read_file(dir + "/train_args.txt").find("--param-spread"), std::string::npos);
  EXPECT_NE(read_file(dir + "/train_args.txt").find("--rates"), std::string::npos);
  EXPECT_NE(read_file(dir + "/logs/sim_worker_0.log").find("the deployed controller in the loop: the LQR catches (level 3) toward EP1, EP3"),
            std::string::npos) << read_file(dir + "/logs/sim_worker_0.log");
  // The worker was given the rate estimate (not its default, the observer).
  EXPECT_NE(read_file(dir + "/logs/sim_worker_0.log").find("deployed path: the rig's encoders (rate estimate: compensated)"),
            std::string::npos) << read_file(dir + "/logs/sim_worker_0.log");
  const auto left = new_port_files(kDomain, port_files_before);
  EXPECT_TRUE(left.empty()) << "left in /dev/shm: " << *left.begin();
}

TEST(PlaneE2E, ConfigErrorsAreReportedBeforeAnythingStarts) {
  const std::string dir = fresh_dir("bad_config");
  test::expect_refused({RDIP_BIN, "train", "--workers", "2", "--run-dir", dir, "--batch", "5000", "--buffer", "10000"},
                       "--batch");
  EXPECT_FALSE(fs::exists(dir + "/logs"));
  test::expect_refused({RDIP_BIN, "train", "--workers", "2", "--run-dir", dir, "--envs", "0"},
                       "--envs: must be in [1, 4096], got 0");
  test::expect_refused({RDIP_BIN, "train", "--workers", "2", "--run-dir", dir, "--prioritized", "--per-alpha", "3"},
                       "--per-alpha: must be in [0, 1], got 3");
  // A misspelt key in a --config file, and a folder with a run's files but no checkpoint.
  const std::string misspelt = dir + "_misspelt.toml", foreign = dir + "_foreign";
  std::ofstream(misspelt) << "prioritised = true\n";
  fs::create_directories(foreign);
  std::ofstream(foreign + "/policy.rdpol") << "my exported policy";
  for (const std::vector<std::string>& argv :
       {std::vector<std::string>{RDIP_BUFFER, "--capacity", "0"}, {RDIP_BUFFER, "--samples-per-insert", "8", "--tolerance", "1"},
        {RDIP_LEARNER, "--run-dir", dir, "--batch", "0"}, {RDIP_LEARNER, "--run-dir", dir, "--batch", "2000"},
        {RDIP_WORKER, "--envs", "0"}, {RDIP_WORKER, "--publish-batch", "100000"}, {RDIP_WORKER, "--no-such-flag"},
        {RDIP_WORKER, "--rates", "difference"}, {RDIP_WORKER, "--encoders", "--rates", "kalman"},
        {RDIP_BUFFER, "--qos-file", "/nonexistent.xml"}, {RDIP_BUFFER, "--prioritized", "--per-eps", "0"},
        {RDIP_BUFFER, "--per-alpha", "0.5"}, {RDIP_BIN, "monitor", "--once", "--every", "2"},
        {RDIP_WORKER, "--discovery-server", "foo:bar"}, {RDIP_WORKER, "--discovery-server", "127.0.0.1:11811:11811"},
        {RDIP_WORKER, "--cvode-seconds", "inf"}, {RDIP_BUFFER, "--min-size", "-1"}, {RDIP_LEARNER, "--seed", "-1"},
        {RDIP_LEARNER, "--run-dir", dir, "--rate-scale", "nan"}, {RDIP_BUFFER, "--config", misspelt},
        {RDIP_BUFFER, "--tolerance", "100"}, {RDIP_BUFFER, "--snapshot-every", "5"},
        {RDIP_WORKER, "--latency-ms", "2", "--cvode-fraction", "1"}, {RDIP_LEARNER, "--run-dir", dir + "_never", "--resume"},
        {RDIP_LEARNER, "--run-dir", foreign}}) {
    const auto s = run_command(argv);
    EXPECT_EQ(s.exit_code, 2) << argv[0] << " " << argv[1] << ": " << s.err;
    EXPECT_EQ(test::split_lines(s.err).size(), 1u) << s.err;
  }
  // Each names the flag given (not a config field), and one option against another both.
  for (const auto& [argv, text] : std::vector<std::pair<std::vector<std::string>, std::string>>{
           {{RDIP_LEARNER, "--run-dir", dir, "--lr", "-1"}, "learner: --lr: must be a number > 0, got -1"},
           {{RDIP_LEARNER, "--run-dir", dir, "--gamma", "1"}, "learner: --gamma: must be in (0, 1), got 1"},
           {{RDIP_LEARNER, "--run-dir", dir, "--gamma", "0.99999999"},  // a float option holds it as 1
            "learner: --gamma: must be in (0, 1), got 0.99999999 (1 as a float)"},
           {{RDIP_LEARNER, "--run-dir", dir, "--actor-hidden", "64,0"}, "learner: --actor-hidden: must be in [1, 4096], got 0"},
           {{RDIP_LEARNER, "--run-dir", dir, "--drop", "25"}, "learner: --drop (25) must be less than --quantiles (25)"},
           {{RDIP_LEARNER, "--run-dir", dir, "--domain", "300"}, "learner: --domain: must be in [0, 232], got 300"},
           {{RDIP_BUFFER, "--capacity", "0"}, "replay_buffer: --capacity: must be in [1, 268435456], got 0"},
           {{RDIP_BUFFER, "--samples-per-insert", "8", "--tolerance", "1"},
            "replay_buffer: --tolerance (1) must be at least --samples-per-insert (8)"},
           {{RDIP_BUFFER, "--snapshot", "/nonexistent/buffer.snapshot"}, "replay_buffer: --snapshot: the folder '/nonexistent' does not exist"},
           {{RDIP_BUFFER, "--prioritized", "--per-eps", "0"}, "replay_buffer: --per-eps: must be a number > 0, got 0"},
           {{RDIP_WORKER, "--envs", "0"}, "sim_worker: --envs: must be in [1, 4096], got 0"},
           {{RDIP_WORKER, "--cvode-seconds", "inf"}, "sim_worker: --cvode-seconds: must be in (0, 3600], got inf"},
           {{RDIP_WORKER, "--start-at-target", "0.5", "--start-at-equilibrium", "0.75"},
            "sim_worker: --start-at-equilibrium (0.75) + --start-at-target (0.5) must be at most 1"},
           {{RDIP_WORKER, "--fixed-target", "4"}, "sim_worker: --fixed-target: must be in [-1, 3], got 4"},
           {{RDIP_WORKER, "--rates", "observer"}, "sim_worker: --rates observer needs --encoders"},
           {{RDIP_WORKER, "--discovery-server", "foo:bar"}, "sim_worker: --discovery-server: must be IPV4:PORT"}}) {
    const auto s = run_command(argv);
    EXPECT_EQ(s.exit_code, 2) << text;
    EXPECT_NE(s.err.find(text), std::string::npos) << s.err;
  }
  EXPECT_FALSE(fs::exists(dir + "_never"));  // a refused resume makes no folder
  EXPECT_EQ(test::read_file(foreign + "/policy.rdpol"), "my exported policy");
  fs::remove_all(foreign);
  fs::remove(misspelt);
  // rdip monitor appends only to a monitor CSV, and refuses a NaN duration.
  const std::string other = dir + "_progress.csv";
  std::ofstream(other) << "my,own\n1,2\n";
  test::expect_refused({RDIP_BIN, "monitor", "--domain", "231", "--csv", other, "--duration", "0.1"},
                       "is not a monitor CSV (its header differs)");
  EXPECT_EQ(test::read_file(other), "my,own\n1,2\n");
  fs::remove(other);
  test::expect_refused({RDIP_BIN, "monitor", "--domain", "231", "--duration", "nan"},
                       "--duration: must be a finite number >= 0, got nan");
}

}  // namespace
}  // namespace rdip
