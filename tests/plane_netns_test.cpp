// The training plane across hosts (issue 4), on one machine: network namespaces are the hosts.
// H0 runs the Fast DDS discovery server, the replay buffer and the learner; H1 and H2 run one
// sim_worker each; every process joins through the discovery server with the network participant
// profile. The hosts are linked by veth pairs to a Linux bridge in a fourth ("switch") namespace,
// 10.250.0.1 (H0), .2 (H1), .3 (H2) on 10.250.0.0/24; nothing else is reachable from them, and
// the services use UDP only (deploy/qos; shared memory would not cross namespaces either), so
// the plane's traffic really goes over the veth links. Asserted: transitions of both worker hosts
// reach the buffer and the learner updates; while H1's link is down the learner keeps updating on
// H2's data and nothing new of H1 is heard; once it is up again H1's worker contributes again;
// then H2's link is down for 26 s, past Fast DDS's 20 s participant lease, and its worker rejoins
// and contributes. Nothing is left behind: namespaces deleted and processes ended (also when the
// test fails), the services use no Fast DDS shared memory, and none is left in /dev/shm.
// Needs root (CAP_SYS_ADMIN and CAP_NET_ADMIN for `ip netns add` and veth): where the machine does
// not allow it, the test says so on one line and is skipped. Domain 23.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include "test_util/fastdds_shm.h"
#include "test_util/run_command.h"

namespace rdip {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using test::eventually;
using test::read_file;
using test::run_command;

constexpr int kDomain = 23;
constexpr const char* kPrefix = "rdipt-";  // namespaces of this test: rdipt-<pid>-<role>
const std::string kServer = "10.250.0.1";
const std::string kServerPort = kServer + ":11811";

std::string find_program(const std::vector<std::string>& candidates) {
  for (const auto& c : candidates)
    if (::access(c.c_str(), X_OK) == 0) return c;
  return {};
}

const std::string& ip_bin() {
  static const std::string ip = find_program({"/usr/sbin/ip", "/sbin/ip", "/usr/bin/ip", "/bin/ip"});
  return ip;
}

test::CommandResult ip(std::vector<std::string> args) {
  args.insert(args.begin(), ip_bin());
  return run_command(args);
}

// Namespaces left by an earlier run that was killed (ctest's timeout: no destructor ran): their
// processes are ended and the namespaces deleted, when the run that made them is gone.
void remove_stale_namespaces() {
  for (const auto& line : test::split_lines(ip({"netns", "list"}).out)) {
    const std::string name = line.substr(0, line.find(' '));
    if (name.rfind(kPrefix, 0) != 0) continue;
    const pid_t owner = std::atoi(name.c_str() + std::strlen(kPrefix));
    if (owner <= 0 || (::kill(owner, 0) == 0 || errno != ESRCH)) continue;
    for (const auto& p : test::split_lines(ip({"netns", "pids", name}).out))
      if (const pid_t pid = std::atoi(p.c_str()); pid > 0) ::kill(pid, SIGKILL);
    (void)ip({"netns", "delete", name});
  }
}

// The hosts: namespaces <prefix>h0..h2 with eth0 (10.250.0.1..3/24), each a veth pair to port
// p0..p2 of bridge br0 in namespace <prefix>sw. Deleted, with all of it, when destroyed.
class Hosts {
 public:
  // Empty when all is set up, else why not (the machine does not permit it: the test skips).
  std::string setup() {
    remove_stale_namespaces();
    const std::string base = kPrefix + std::to_string(::getpid()) + "-";
    sw_ = base + "sw";
    for (int i = 0; i < 3; ++i) hosts_.push_back(base + "h" + std::to_string(i));
    for (const auto& ns : std::vector<std::string>{sw_, hosts_[0], hosts_[1], hosts_[2]}) {
      const auto r = ip({"netns", "add", ns});
      if (r.exit_code != 0) return "'ip netns add " + ns + "' failed: " + first_line(r.err);
      made_.push_back(ns);
      if (auto why = run_ip({"-n", ns, "link", "set", "lo", "up"}); !why.empty()) return why;
    }
    if (auto why = run_ip({"-n", sw_, "link", "add", "br0", "type", "bridge"}); !why.empty()) return why;
    if (auto why = run_ip({"-n", sw_, "link", "set", "br0", "up"}); !why.empty()) return why;
    for (int i = 0; i < 3; ++i) {
      const std::string port = port_name(i);
      for (const auto& args : std::vector<std::vector<std::string>>{
               {"-n", hosts_[i], "link", "add", "eth0", "type", "veth", "peer", "name", port, "netns", sw_},
               {"-n", sw_, "link", "set", port, "master", "br0"},
               {"-n", sw_, "link", "set", port, "up"},
               {"-n", hosts_[i], "addr", "add", address(i) + "/24", "dev", "eth0"},
               {"-n", hosts_[i], "link", "set", "eth0", "up"}})
        if (auto why = run_ip(args); !why.empty()) return why;
    }
    return {};
  }
  ~Hosts() {
    for (const auto& ns : made_) {
      // Normally empty by now (every Child is gone); a process that is not is ended here.
      for (const auto& p : test::split_lines(ip({"netns", "pids", ns}).out))
        if (const pid_t pid = std::atoi(p.c_str()); pid > 0) ::kill(pid, SIGKILL);
      (void)ip({"netns", "delete", ns});
    }
  }
  const std::string& host(int i) const { return hosts_[i]; }
  static std::string address(int i) { return "10.250.0." + std::to_string(i + 1); }
  // Host i's link to the switch, down or up (its port on the bridge: the cable is pulled).
  bool set_link(int i, bool up) {
    return ip({"-n", sw_, "link", "set", port_name(i), up ? "up" : "down"}).exit_code == 0;
  }
  std::vector<std::string> names() const { return made_; }

 private:
  static std::string port_name(int i) {
    std::string p = "p";
    p += std::to_string(i);
    return p;
  }
  static std::string first_line(const std::string& s) {
    const auto lines = test::split_lines(s);
    return lines.empty() ? "(no message)" : lines[0];
  }
  std::string run_ip(const std::vector<std::string>& args) {
    const auto r = ip(args);
    if (r.exit_code == 0) return {};
    std::string cmd = "ip";
    for (const auto& a : args) cmd += " " + a;
    return "'" + cmd + "' failed: " + first_line(r.err);
  }
  std::string sw_;
  std::vector<std::string> hosts_, made_;
};

// A process in a namespace (`ip netns exec NS argv...`: ip execs the program, so the pid is the
// program's), stdout and stderr to a file. It gets SIGTERM when this test process dies (ctest's
// timeout), and when destroyed: SIGTERM (a clean shutdown that deletes its participant), SIGKILL
// after 30 s. `stop_signal` replaces SIGTERM for a program that cleans up only on another
// (fast-discovery-server: SIGINT; killed by SIGTERM it leaves its shared memory in /dev/shm).
class Child {
 public:
  Child(const std::string& ns, const std::vector<std::string>& argv, const std::string& out, int stop_signal = SIGTERM)
      : out_(out), stop_signal_(stop_signal) {
    std::vector<std::string> full = {ip_bin(), "netns", "exec", ns};
    full.insert(full.end(), argv.begin(), argv.end());
    std::vector<char*> args;
    for (const auto& a : full) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    const pid_t parent = ::getpid();
    pid_ = ::fork();
    if (pid_ == 0) {  // only async-signal-safe calls until exec
      ::prctl(PR_SET_PDEATHSIG, stop_signal);
      if (::getppid() != parent) ::_exit(127);
      const int in = ::open("/dev/null", O_RDONLY);
      const int fd = ::open(out_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (in < 0 || fd < 0) ::_exit(127);
      ::dup2(in, 0), ::dup2(fd, 1), ::dup2(fd, 2);
      ::execv(args[0], args.data());
      ::_exit(127);
    }
  }
  ~Child() {
    if (pid_ <= 0) return;
    ::kill(pid_, stop_signal_);
    if (wait(30s) < 0) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;
  pid_t pid() const { return pid_; }
  std::string output() const { return read_file(out_); }
  bool running() { return pid_ > 0 && !reaped(); }
  // The exit status (128 + N when killed by N), or -1 when it did not exit within `limit`.
  int wait(std::chrono::seconds limit) {
    const auto deadline = std::chrono::steady_clock::now() + limit;
    while (pid_ > 0 && !reaped() && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(20ms);
    return pid_ > 0 ? -1 : status_;
  }
  int stop(std::chrono::seconds limit) {
    if (pid_ <= 0) return status_;
    ::kill(pid_, stop_signal_);
    return wait(limit);
  }

 private:
  // True once the process has exited (its status in status_, pid_ -1: never signalled again).
  bool reaped() {
    int status = 0;
    const pid_t r = ::waitpid(pid_, &status, WNOHANG);
    if (r == 0) return false;
    status_ = r == pid_ ? (WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status)) : -1;
    pid_ = -1;
    return true;
  }
  pid_t pid_ = -1;
  int status_ = -1;
  std::string out_;
  int stop_signal_;
};

std::vector<std::string> bus_args() {
  return {"--domain", std::to_string(kDomain), "--participant-profile", "rdip_participant_network", "--discovery-server",
          kServerPort};
}

// `rdip monitor --once` in H0: KIND/KEY -> field -> value.
using Snapshot = std::map<std::string, std::map<std::string, double>>;
Snapshot monitor_once(const std::string& ns, std::string* raw = nullptr) {
  std::vector<std::string> argv = {ip_bin(), "netns", "exec", ns, RDIP_BIN, "monitor", "--once", "--wait", "4"};
  for (const auto& a : bus_args()) argv.push_back(a);
  const auto r = run_command(argv);
  if (raw) *raw = r.out + r.err;
  Snapshot seen;
  for (const auto& line : test::split_lines(r.out)) {
    std::istringstream in(line);
    std::string kind, key;
    in >> kind >> key;
    auto& f = seen[kind + "/" + key];
    for (std::string kv; in >> kv;) {
      const auto eq = kv.find('=');
      if (eq != std::string::npos) f[kv.substr(0, eq)] = std::strtod(kv.c_str() + eq + 1, nullptr);
    }
  }
  return seen;
}

double get(const Snapshot& s, const std::string& who, const std::string& field) {
  const auto it = s.find(who);
  if (it == s.end() || !it->second.count(field)) return -1;
  return it->second.at(field);
}

double learner_updates(const Snapshot& s) {
  for (const auto& [who, f] : s)
    if (who.rfind("learner/", 0) == 0 && f.count("updates")) return f.at("updates");
  return -1;
}
double buffer_inserted(const Snapshot& s) {
  for (const auto& [who, f] : s)
    if (who.rfind("buffer/", 0) == 0 && f.count("inserted")) return f.at("inserted");
  return -1;
}

const std::string kW1 = "worker/sim_worker/1";  // on H1
const std::string kW2 = "worker/sim_worker/2";  // on H2

bool mapped_by_a_process(const std::string& name) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/proc", ec)) {
    const std::string pid = e.path().filename().string();
    if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
    if (read_file("/proc/" + pid + "/maps").find("/dev/shm/" + name) != std::string::npos) return true;
  }
  return false;
}

TEST(PlaneNetns, PoolSurvivesAWorkerHostLinkGoingDownAndUp) {
  if (::geteuid() != 0) {
    std::printf("plane_netns_test: SKIPPED: needs root to create network namespaces (euid %d)\n", ::geteuid());
    GTEST_SKIP() << "needs root to create network namespaces";
  }
  const std::string server_bin = find_program({"/usr/bin/fast-discovery-server", "/usr/local/bin/fast-discovery-server"});
  if (ip_bin().empty() || server_bin.empty()) {
    std::printf("plane_netns_test: SKIPPED: needs iproute2's ip and fast-discovery-server (fastdds-tools)\n");
    GTEST_SKIP() << "needs ip and fast-discovery-server";
  }
  const std::string dir = testing::TempDir() + "plane_netns_" + std::to_string(::getpid());
  std::set<std::string> ours;  // Fast DDS files in /dev/shm that this test's processes used
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  {
    Hosts hosts;  // destroyed after every Child below
    if (const std::string why = hosts.setup(); !why.empty()) {
      std::printf("plane_netns_test: SKIPPED: this machine does not permit network namespaces here: %s\n", why.c_str());
      GTEST_SKIP() << "network namespaces not permitted: " << why;
    }
    fs::remove_all(dir);
    fs::create_directories(dir + "/run");
    const std::string& h0 = hosts.host(0);
    const auto B = bus_args();
    auto with_bus = [&](std::vector<std::string> v) {
      v.insert(v.end(), B.begin(), B.end());
      return v;
    };
    // Small networks and batches: the run is about the links, not the learning.
    Child server(h0, {server_bin, "-i", "0", "-l", kServer, "-p", "11811"}, dir + "/server.out", SIGINT);
    Child buffer(h0, with_bus({RDIP_BUFFER, "--capacity", "20000", "--min-size", "500", "--samples-per-insert", "32",
                               "--tolerance", "8704", "--snapshot", dir + "/run/buffer.snapshot", "--snapshot-every",
                               "1000", "--stats-every", "0.5"}),
                 dir + "/buffer.out");
    Child learner(h0, with_bus({RDIP_LEARNER, "--run-dir", dir + "/run", "--batch", "32", "--actor-hidden", "32,32",
                                "--critic-hidden", "32,32", "--publish-every", "20", "--metrics-every", "0.5",
                                "--checkpoint-every", "1000"}),
                  dir + "/learner.out");
    auto worker = [&](int k) {
      return with_bus({RDIP_WORKER, "--index", std::to_string(k), "--envs", "4", "--actor-hidden", "32,32",
                       "--episode-steps", "100", "--publish-batch", "64", "--cvode-fraction", "0", "--stats-every", "0.5"});
    };
    Child w1(hosts.host(1), worker(1), dir + "/worker1.out");
    Child w2(hosts.host(2), worker(2), dir + "/worker2.out");
    auto logs = [&] {
      return "\n--- server\n" + server.output() + "\n--- buffer\n" + buffer.output() + "\n--- learner\n" +
             learner.output() + "\n--- worker 1 (H1)\n" + w1.output() + "\n--- worker 2 (H2)\n" + w2.output();
    };
    for (Child* c : {&server, &buffer, &learner, &w1, &w2}) ASSERT_GT(c->pid(), 0);

    // 1. Both worker hosts feed the buffer, the learner updates and its policy reaches both.
    Snapshot s;
    std::string raw;
    const bool flowing = eventually([&] {
      s = monitor_once(h0, &raw);
      return get(s, kW1, "steps") >= 1000 && get(s, kW2, "steps") >= 1000 && buffer_inserted(s) >= 2000 &&
             learner_updates(s) > 0 && get(s, kW1, "policy_version") >= 1 && get(s, kW2, "policy_version") >= 1;
    }, 90s);
    ASSERT_TRUE(flowing) << "last monitor view:\n" << raw << logs();
    std::printf("plane_netns_test: flowing at %.1f s: worker 1 %.0f steps, worker 2 %.0f steps, buffer %.0f inserted, "
                "learner %.0f updates\n", elapsed(), get(s, kW1, "steps"), get(s, kW2, "steps"), buffer_inserted(s),
                learner_updates(s));

    // What this test's processes hold in /dev/shm: all of it must go. The services hold none (the
    // network profile has no shared-memory transport, deploy/qos); the discovery server, with
    // Fast DDS's default transports, may.
    std::set<std::string> services_shm;
    auto note_shm = [&] {
      for (Child* c : {&server, &buffer, &learner, &w1, &w2})
        if (c->running())
          for (const auto& f : test::fastdds_shm_mapped_by(c->pid())) {
            ours.insert(f);
            if (c != &server) services_shm.insert(f);
          }
    };
    note_shm();

    // 2. H1's link goes down: the learner goes on with H2's data; nothing new of H1 arrives.
    ASSERT_TRUE(hosts.set_link(1, false));
    const auto down_at = std::chrono::steady_clock::now();
    std::this_thread::sleep_for(1s);  // what was in flight has landed
    const double updates_down = learner_updates(s), w2_down = get(s, kW2, "steps");
    std::vector<double> w1_seen_down;
    Snapshot d;
    const bool went_on = eventually([&] {
      d = monitor_once(h0, &raw);
      w1_seen_down.push_back(get(d, kW1, "steps"));
      return learner_updates(d) > updates_down + 50 && get(d, kW2, "steps") > w2_down + 500 &&
             std::chrono::steady_clock::now() - down_at >= 6s;
    }, 30s);
    EXPECT_TRUE(went_on) << "with H1 down, last monitor view:\n" << raw << logs();
    // A monitor started in H0 now can hear worker 1 only over H1's link (no shared memory across
    // namespaces): it must not hear it at all.
    int w1_heard = 0;
    for (double v : w1_seen_down) w1_heard += v >= 0;
    EXPECT_EQ(w1_heard, 0) << "worker 1 heard with its link down: the traffic does not only go over veth";
    std::printf("plane_netns_test: H1 down for %.1f s: learner %.0f -> %.0f updates, worker 2 %.0f -> %.0f steps, "
                "worker 1 heard in %d of %zu monitor views\n",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - down_at).count(), updates_down,
                learner_updates(d), w2_down, get(d, kW2, "steps"), w1_heard, w1_seen_down.size());

    // 3. H1's link comes back: its worker is heard again, then contributes again: its steps go on by
    // more than its transitions writer can hold unacknowledged (4 batches of 64), so the buffer
    // takes its transitions; the buffer and the learner go on too.
    ASSERT_TRUE(hosts.set_link(1, true));
    const auto up_at = std::chrono::steady_clock::now();
    const double inserted_up = buffer_inserted(d), updates_up = learner_updates(d);
    double w1_heard_again = -1, heard_after = 0;
    Snapshot u;
    const bool resumed = eventually([&] {
      u = monitor_once(h0, &raw);
      if (w1_heard_again < 0) {
        w1_heard_again = get(u, kW1, "steps");
        heard_after = std::chrono::duration<double>(std::chrono::steady_clock::now() - up_at).count();
        return false;
      }
      return get(u, kW1, "steps") > w1_heard_again + 500 && buffer_inserted(u) > inserted_up + 1000 &&
             learner_updates(u) > updates_up;
    }, 45s);
    EXPECT_TRUE(resumed) << "after H1 came back, last monitor view:\n" << raw << logs();
    if (w1_heard_again < 0)
      std::printf("plane_netns_test: H1 up: worker 1 not heard again within %.1f s\n",
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - up_at).count());
    else
      std::printf("plane_netns_test: H1 up: worker 1 heard again after %.1f s at %.0f steps, %.0f steps after %.1f s; "
                  "buffer %.0f inserted, learner %.0f updates\n", heard_after, w1_heard_again, get(u, kW1, "steps"),
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - up_at).count(), buffer_inserted(u),
                  learner_updates(u));
    // 3b. H2's link down for longer than Fast DDS's participant lease (20 s): the server and the
    // buffer drop H2's participant; when the link is back, worker 2 rediscovers and contributes.
    ASSERT_TRUE(hosts.set_link(2, false));
    const auto long_down_at = std::chrono::steady_clock::now();
    std::this_thread::sleep_for(26s);
    const double w1_before_up = get(monitor_once(h0, &raw), kW1, "steps");
    ASSERT_TRUE(hosts.set_link(2, true));
    const auto long_up_at = std::chrono::steady_clock::now();
    const double inserted_long = buffer_inserted(monitor_once(h0, &raw));
    double w2_heard = -1, w2_heard_after = 0;
    Snapshot l;
    const bool rejoined = eventually([&] {
      l = monitor_once(h0, &raw);
      if (w2_heard < 0) {
        w2_heard = get(l, kW2, "steps");
        w2_heard_after = std::chrono::duration<double>(std::chrono::steady_clock::now() - long_up_at).count();
        return false;
      }
      return get(l, kW2, "steps") > w2_heard + 500 && buffer_inserted(l) > inserted_long + 1000;
    }, 60s);
    EXPECT_TRUE(rejoined) << "after H2's 26 s outage, last monitor view:\n" << raw << logs();
    EXPECT_GT(get(l, kW1, "steps"), w1_before_up) << "worker 1 stopped during H2's outage";
    std::printf("plane_netns_test: H2 down %.1f s (past the 20 s lease), up: worker 2 heard again after %.1f s at "
                "%.0f steps, %.0f after %.1f s\n",
                std::chrono::duration<double>(long_up_at - long_down_at).count(), w2_heard_after, w2_heard,
                get(l, kW2, "steps"), std::chrono::duration<double>(std::chrono::steady_clock::now() - long_up_at).count());

    for (Child* c : {&server, &buffer, &learner, &w1, &w2}) EXPECT_TRUE(c->running()) << logs();

    note_shm();
    std::string held;
    for (const auto& f : services_shm) held += " " + f;
    EXPECT_TRUE(services_shm.empty()) << "the services hold Fast DDS shared memory:" << held;
    // The scan itself works: the discovery server, with Fast DDS's default transports, maps some.
    EXPECT_FALSE(ours.empty()) << "no Fast DDS shared memory seen even in the discovery server's maps";

    // 4. Clean shutdown, workers first (as the launcher does), then learner, buffer, server.
    EXPECT_EQ(w1.stop(30s), 0) << w1.output();
    EXPECT_EQ(w2.stop(30s), 0) << w2.output();
    EXPECT_EQ(learner.stop(60s), 0) << learner.output();
    EXPECT_EQ(buffer.stop(60s), 0) << buffer.output();
    EXPECT_EQ(server.stop(20s), 0) << server.output();
  }
  // The namespaces are gone, and nothing of Fast DDS is left in /dev/shm.
  const auto left = ip({"netns", "list"}).out;
  EXPECT_EQ(left.find(kPrefix + std::to_string(::getpid()) + "-"), std::string::npos) << left;
  // Files of other processes (tests running beside this one) are not looked at; a file still
  // mapped by a live process is not left behind.
  for (const auto& f : test::fastdds_port_files(kDomain)) ours.insert(f);
  std::vector<std::string> leftovers;
  eventually([&] {
    leftovers.clear();
    for (const auto& f : ours)
      if (fs::exists("/dev/shm/" + f) && !mapped_by_a_process(f)) leftovers.push_back(f);
    return leftovers.empty();
  }, 5s);
  for (const auto& f : leftovers) {
    ADD_FAILURE() << "left in /dev/shm: " << f;
    std::error_code ec;
    fs::remove("/dev/shm/" + f, ec);  // reported; the machine is left clean all the same
  }
  if (!testing::Test::HasFailure()) fs::remove_all(dir);  // kept, with every process's output, when it failed
  std::printf("plane_netns_test: done in %.1f s; %zu Fast DDS files in /dev/shm used, %zu left\n", elapsed(), ours.size(),
              leftovers.size());
}

}  // namespace
}  // namespace rdip
