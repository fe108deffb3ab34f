// The training plane end to end with the real binaries (issue 4): `rdip train --workers` runs
// buffer, learner and workers; transitions flow, the learner updates, workers act with new
// policy versions and `rdip monitor --once` sees all of it; a worker killed with SIGKILL is
// restarted while the learner goes on; a buffer killed with SIGKILL comes back with its snapshot;
// Ctrl-C checkpoints and --resume continues from the checkpoint. Bad input: malformed, non-finite
// and out-of-range transitions are counted and never stored, an oversize sample request is
// refused, and config errors stop everything before it starts. With --prioritized the buffer
// samples by priority and applies the learner's priority updates. Domains 20-22.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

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
#include "test_util/fastdds_shm.h"
#include "test_util/run_command.h"

extern char** environ;

namespace rdip {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using test::eventually;
using test::read_file;
using test::run_command;

std::string fresh_dir(const std::string& name) {
  const std::string d = testing::TempDir() + "plane_e2e_" + name;
  fs::remove_all(d);
  return d;
}

// A child process writing stdout and stderr to a file; killed and reaped when destroyed.
class Child {
 public:
  Child(const std::vector<std::string>& argv, const std::string& out) : out_(out) {
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 1, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&fa, 1, 2);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    if (posix_spawn(&pid_, args[0], &fa, nullptr, args.data(), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&fa);
  }
  // A test that fails midway still stops the plane in order (the launcher's SIGTERM path), so
  // that no service outlives it; SIGKILL only when that takes too long.
  ~Child() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGTERM);
    if (wait(std::chrono::seconds(60)) < 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  pid_t pid() const { return pid_; }
  std::string output() const { return read_file(out_); }
  // The exit status (128 + N when killed by N), or -1 when it did not exit within `limit`.
  int wait(std::chrono::seconds limit) {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    int status = 0;
    while (std::chrono::steady_clock::now() < deadline) {
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      std::this_thread::sleep_for(20ms);
    }
    return -1;
  }
  void signal(int sig) const { ::kill(pid_, sig); }

 private:
  pid_t pid_ = -1;
  std::string out_;
};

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
  auto r = run_command({RDIP_BIN, "train", "--workers", "2", "--run-dir", dir, "--batch", "5000", "--buffer", "10000"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(test::split_lines(r.err).size(), 1u) << r.err;
  EXPECT_NE(r.err.find("--batch"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir + "/logs"));
  r = run_command({RDIP_BIN, "train", "--workers", "2", "--run-dir", dir, "--envs", "0"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--envs: must be in [1, 4096], got 0"), std::string::npos) << r.err;
  r = run_command({RDIP_BIN, "train", "--workers", "2", "--run-dir", dir, "--prioritized", "--per-alpha", "3"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--per-alpha: must be in [0, 1], got 3"), std::string::npos) << r.err;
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
  r = run_command({RDIP_BIN, "monitor", "--domain", "231", "--csv", other, "--duration", "0.1"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("is not a monitor CSV (its header differs)"), std::string::npos) << r.err;
  EXPECT_EQ(test::read_file(other), "my,own\n1,2\n");
  fs::remove(other);
  r = run_command({RDIP_BIN, "monitor", "--domain", "231", "--duration", "nan"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--duration: must be a finite number >= 0, got nan"), std::string::npos) << r.err;
}

idl::TransitionBatch good_batch(int n) {
  idl::TransitionBatch b;
  b.worker("plane_e2e");
  b.obs_size(10);
  b.act_size(1);
  b.obs(std::vector<float>(n * 10, 0.5f));
  b.next_obs(std::vector<float>(n * 10, 0.25f));
  b.act(std::vector<float>(n, 0.5f));
  b.reward(std::vector<float>(n, 1.0f));
  b.terminal(std::vector<std::uint8_t>(n, 0));
  return b;
}

// The buffer as workers and a learner see it: one participant with the transitions and
// sample-request writers, the sample and stats readers, and with `prioritized` the
// priority-update writer; connect() waits until the buffer has matched them.
struct BufferClient {
  bus::Participant p;
  bus::Writer<idl::TransitionBatch> tw;
  bus::Writer<idl::SampleRequest> rq;
  bus::Reader<idl::SampleBatch> sb;
  bus::Reader<idl::BufferStats> sr;
  std::optional<bus::Writer<idl::PriorityUpdate>> pw;
  idl::BufferStats last;

  static Result<BufferClient> connect(int domain, const std::string& name, bool prioritized) {
    bus::BusOptions o;
    o.domain_id = domain;
    o.name = name;
    auto p = bus::Participant::create(o);
    if (!p) return Error{p.message()};
    namespace pl = bus::plane;
    auto tw = p->writer<idl::TransitionBatch, idl::TransitionBatchPubSubType>(pl::kTransitions, pl::kTransitionsWriter);
    auto rq = p->writer<idl::SampleRequest, idl::SampleRequestPubSubType>(pl::kSampleRequest, pl::kSampleRequestWriter);
    auto sb = p->reader<idl::SampleBatch, idl::SampleBatchPubSubType>(pl::kSampleBatch, pl::kSampleBatchReader);
    auto sr = p->reader<idl::BufferStats, idl::BufferStatsPubSubType>(pl::kBufferStats, pl::kStatsReader);
    if (!tw || !rq || !sb || !sr) return Error{"cannot create the client's endpoints"};
    std::optional<bus::Writer<idl::PriorityUpdate>> pw;
    if (prioritized) {
      auto w = p->writer<idl::PriorityUpdate, idl::PriorityUpdatePubSubType>(pl::kPriorityUpdate, pl::kPriorityUpdateWriter);
      if (!w) return Error{w.message()};
      pw.emplace(std::move(*w));
    }
    BufferClient c{std::move(*p), std::move(*tw), std::move(*rq), std::move(*sb), std::move(*sr), std::move(pw), {}};
    if (!eventually([&] {
          return c.tw.matched() == 1 && c.rq.matched() == 1 && c.sb.matched() == 1 && (!c.pw || c.pw->matched() == 1);
        }, 20s))
      return Error{"the buffer did not match the client within 20 s"};
    return c;
  }

  // Until the latest BufferStats satisfies ok (kept in `last`).
  bool wait_for(const std::function<bool(const idl::BufferStats&)>& ok, std::chrono::seconds limit) {
    return eventually([&] {
      for (idl::BufferStats s; sr.take(s);) last = s;
      return ok(last);
    }, limit);
  }
};

// A buffer whose batches do not fit the learner (one-hot observations, 13, for a learner of the
// scalar EP, 10): the learner stops with both sizes and the flag to change named, and keeps the
// run's checkpoint rather than losing its updates.
TEST(PlaneE2E, ALearnerGivenMisfitBatchesNamesTheSizesAndCheckpoints) {
  constexpr int kDomain = 24;
  const std::string dir = fresh_dir("misfit");
  fs::create_directories(dir);
  Child buffer({RDIP_BUFFER, "--domain", std::to_string(kDomain), "--capacity", "1000", "--obs-size", "13",
                "--min-size", "1", "--stats-every", "0.2"},
               dir + "/buffer.out");
  auto client = BufferClient::connect(kDomain, "plane_e2e_misfit", false);
  ASSERT_TRUE(client.ok()) << client.message() << "\n" << buffer.output();
  idl::TransitionBatch b = good_batch(64);
  b.obs_size(13);
  b.obs(std::vector<float>(64 * 13, 0.5f));
  b.next_obs(std::vector<float>(64 * 13, 0.25f));
  ASSERT_TRUE(client->tw.write(b).ok());
  ASSERT_TRUE(client->wait_for([](const idl::BufferStats& s) { return s.inserted() == 64; }, 20s));
  Child learner({RDIP_LEARNER, "--domain", std::to_string(kDomain), "--run-dir", dir + "/run", "--batch", "32",
                 "--actor-hidden", "32,32", "--critic-hidden", "32,32"},
                dir + "/learner.out");
  const int status = learner.wait(60s);
  const std::string out = learner.output();
  EXPECT_NE(status, 0) << out;
  EXPECT_NE(out.find("a SampleBatch of 32 transitions of obs_size 13 and act_size 1 does not match this learner's --batch "
                     "32, observation size 10 (--ep-encoding)"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("(checkpointed at 0 updates)"), std::string::npos) << out;
  EXPECT_TRUE(fs::exists(dir + "/run/agent.ckpt"));

  // The run's options are saved beside the checkpoint: a resume with another value is refused,
  // naming it; the same values (another spelling, a default given) resume, and meet the misfit.
  const std::string args = read_file(dir + "/run/learner.args");
  EXPECT_NE(args.find("--batch 32\n"), std::string::npos) << args;
  EXPECT_NE(args.find("--lr 0.0003  (default)\n"), std::string::npos) << args;
  const std::vector<std::string> same = {RDIP_LEARNER, "--domain", std::to_string(kDomain), "--run-dir", dir + "/run",
                                         "--resume", "--actor-hidden", "32,32", "--critic-hidden", "32,32"};
  std::vector<std::string> other = same;
  other.insert(other.end(), {"--batch", "64"});
  const auto refused = run_command(other);
  EXPECT_EQ(refused.exit_code, 2) << refused.err;
  EXPECT_NE(refused.err.find("have '--batch 32', given '--batch 64': give the run's options (only --total-steps"),
            std::string::npos)
      << refused.err;
  std::vector<std::string> again = same;
  again.insert(again.end(), {"--batch", "32", "--lr", "3e-4", "--publish-every", "7"});
  Child resumed(again, dir + "/resumed.out");
  EXPECT_EQ(resumed.wait(60s), 3) << resumed.output();
  EXPECT_NE(resumed.output().find("does not match this learner's --batch 32"), std::string::npos) << resumed.output();
}

TEST(PlaneE2E, BufferRejectsBadTransitionsRefusesOversizeSamplesAndRestoresItsSnapshot) {
  constexpr int kDomain = 21;
  const std::string dir = fresh_dir("buffer");
  fs::create_directories(dir);
  const std::string snap = dir + "/buffer.snapshot";
  const std::vector<std::string> argv = {RDIP_BUFFER, "--domain", std::to_string(kDomain), "--capacity", "1000",
                                         "--min-size", "1", "--snapshot", snap, "--stats-every", "0.2"};
  auto buffer = std::make_unique<Child>(argv, dir + "/buffer1.out");
  auto client = BufferClient::connect(kDomain, "plane_e2e_client", false);
  ASSERT_TRUE(client.ok()) << client.message() << "\n" << buffer->output();
  BufferClient& stats = *client;
  auto* tw = &client->tw;
  auto* rq = &client->rq;
  auto* sb = &client->sb;

  auto b = good_batch(8);
  b.obs()[0] = NAN;                // transition 0: non-finite
  b.reward()[1] = INFINITY;        // transition 1: non-finite
  b.act()[2] = 2.0f;               // transition 2: action outside [-1, 1]
  b.next_obs()[3 * 10 + 4] = 1e9f; // transition 3: observation out of range
  ASSERT_TRUE(tw->write(b).ok());
  auto malformed = good_batch(5);
  malformed.obs_size(12);          // wrong observation size: all 5 refused
  ASSERT_TRUE(tw->write(malformed).ok());

  EXPECT_TRUE(stats.wait_for([](const idl::BufferStats& s) { return s.inserted() == 4 && s.rejected_range() == 7; }, 20s))
      << "inserted " << stats.last.inserted() << " range " << stats.last.rejected_range();
  EXPECT_EQ(stats.last.rejected_nonfinite(), 2u);
  EXPECT_EQ(stats.last.size(), 4u);
  // The misfit batch is said on stderr once, with both sizes.
  EXPECT_NE(buffer->output().find("batches of worker 'plane_e2e' (obs_size 12, act_size 1) do not fit this buffer's "
                                  "--obs-size 10 and --act-size 1"),
            std::string::npos)
      << buffer->output();

  // A sample over the SampleBatch bound is refused with the reason; a fitting one is served.
  idl::SampleRequest q;
  q.learner("plane_e2e");
  q.seq(1);
  q.batch_size(5000);
  q.credits(1);
  q.reset(true);
  ASSERT_TRUE(rq->write(q).ok());
  idl::SampleBatch got;
  ASSERT_TRUE(eventually([&] { return sb->take(got); }, 10s));
  EXPECT_EQ(got.status(), idl::SAMPLE_REFUSED);
  EXPECT_NE(got.reason().to_string().find("5000"), std::string::npos) << got.reason().to_string();
  q.seq(2);
  q.batch_size(3);
  ASSERT_TRUE(rq->write(q).ok());
  ASSERT_TRUE(eventually([&] { return sb->take(got); }, 10s));
  EXPECT_EQ(got.status(), idl::SAMPLE_OK);
  EXPECT_EQ(got.size(), 3u);
  ASSERT_EQ(got.obs().size(), 30u);
  for (float v : got.obs()) EXPECT_EQ(v, 0.5f);  // only the good transitions were stored
  for (float v : got.act()) EXPECT_EQ(v, 0.5f);

  // SIGTERM writes the snapshot; a new buffer on the same file has the same contents.
  buffer->signal(SIGTERM);
  ASSERT_EQ(buffer->wait(30s), 0) << buffer->output();
  EXPECT_NE(buffer->output().find("4 stored, 4 inserted, 2 rejected (non-finite), 7 rejected (range)"), std::string::npos)
      << buffer->output();
  buffer = std::make_unique<Child>(argv, dir + "/buffer2.out");
  EXPECT_TRUE(eventually([&] { return buffer->output().find("restored 4 transitions") != std::string::npos; }, 20s))
      << buffer->output();
  EXPECT_TRUE(stats.wait_for([](const idl::BufferStats& s) { return s.size() == 4 && s.stamp_ns() > 0 && s.rejected_range() == 7; }, 20s));
  buffer->signal(SIGTERM);
  EXPECT_EQ(buffer->wait(30s), 0) << buffer->output();
}

// A prioritized buffer as a learner sees it: batches carry transition ids and weights; a priority
// update is applied, except one of another buffer epoch, the ids overwritten since (stale), and one
// with a non-finite TD error (refused whole).
TEST(PlaneE2E, PrioritizedBufferAppliesOnlyCurrentPriorityUpdates) {
  constexpr int kDomain = 21;
  const std::string dir = fresh_dir("prioritized_buffer");
  fs::create_directories(dir);
  Child buffer({RDIP_BUFFER, "--domain", std::to_string(kDomain), "--name", "per_buffer", "--capacity", "10",
                "--min-size", "1", "--stats-every", "0.2", "--prioritized"},
               dir + "/buffer.out");
  auto client = BufferClient::connect(kDomain, "plane_e2e_per_client", true);
  ASSERT_TRUE(client.ok()) << client.message() << "\n" << buffer.output();
  BufferClient& stats = *client;
  auto* tw = &client->tw;
  auto* rq = &client->rq;
  auto* sb = &client->sb;
  auto* pw = &*client->pw;
  ASSERT_TRUE(tw->write(good_batch(8)).ok());  // ids 0..7
  ASSERT_TRUE(stats.wait_for([](const idl::BufferStats& s) { return s.inserted() == 8; }, 20s));
  EXPECT_TRUE(stats.last.prioritized());

  idl::SampleRequest q;
  q.learner("plane_e2e_per");
  q.seq(1);
  q.batch_size(4);
  q.credits(1);
  q.reset(true);
  ASSERT_TRUE(rq->write(q).ok());
  idl::SampleBatch got;
  ASSERT_TRUE(eventually([&] { return sb->take(got); }, 10s));
  ASSERT_EQ(got.status(), idl::SAMPLE_OK);
  ASSERT_EQ(got.ids().size(), 4u);
  ASSERT_EQ(got.weights().size(), 4u);
  EXPECT_NE(got.epoch(), 0u);
  for (std::size_t j = 0; j < 4; ++j) {
    EXPECT_LT(got.ids()[j], 8u);
    EXPECT_EQ(got.weights()[j], 1.0f);  // every priority is still the initial one
  }
  auto update = [&](std::uint64_t epoch, std::vector<std::uint64_t> ids, float td) {
    idl::PriorityUpdate u;
    u.learner("plane_e2e_per");
    u.epoch(epoch);
    u.td_errors(std::vector<float>(ids.size(), td));
    u.ids(std::move(ids));
    return pw->write(u).ok();
  };
  ASSERT_TRUE(update(got.epoch(), got.ids(), 0.5f));      // applied: 4
  ASSERT_TRUE(update(got.epoch() + 1, got.ids(), 0.5f));  // another epoch: 4 stale
  ASSERT_TRUE(update(got.epoch(), got.ids(), NAN));       // refused
  EXPECT_TRUE(stats.wait_for([](const idl::BufferStats& s) {
    return s.priorities_applied() == 4 && s.priorities_stale() == 4 && s.priority_updates_refused() == 1;
  }, 20s)) << stats.last.priorities_applied() << " " << stats.last.priorities_stale();
  ASSERT_TRUE(tw->write(good_batch(8)).ok());  // ids 8..15: 0..5 overwritten (capacity 10)
  ASSERT_TRUE(stats.wait_for([](const idl::BufferStats& s) { return s.inserted() == 16; }, 20s));
  ASSERT_TRUE(update(got.epoch(), {0, 1, 9}, 2.0f));  // 9 applied, 0 and 1 stale
  EXPECT_TRUE(stats.wait_for([](const idl::BufferStats& s) { return s.priorities_applied() == 5 && s.priorities_stale() == 6; },
                             20s)) << stats.last.priorities_applied() << " " << stats.last.priorities_stale();
  buffer.signal(SIGTERM);
  ASSERT_EQ(buffer.wait(30s), 0) << buffer.output();
  EXPECT_NE(buffer.output().find("priorities: 5 applied, 6 stale, 1 updates refused"), std::string::npos) << buffer.output();
}

}  // namespace
}  // namespace rdip
