// Hosts for the training plane's tests across machines, on one machine (plane_netns_test.cpp,
// plane_netns_secure_test.cpp): network namespaces <prefix>h0..h2 with eth0 (10.250.0.1..3/24),
// each a veth pair to a Linux bridge in a fourth ("switch") namespace; a process run in one of
// them; `rdip monitor --once` read as a table. Needs root (CAP_SYS_ADMIN and CAP_NET_ADMIN): the
// tests skip, saying so, where the machine does not permit it. Header-only.
#pragma once

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "test_util/run_command.h"

namespace rdip::netns {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using test::read_file;
using test::run_command;

inline constexpr const char* kPrefix = "rdipt-";  // namespaces of these tests: rdipt-<pid>-<role>

inline std::string find_program(const std::vector<std::string>& candidates) {
  for (const auto& c : candidates)
    if (::access(c.c_str(), X_OK) == 0) return c;
  return {};
}

inline const std::string& ip_bin() {
  static const std::string ip = find_program({"/usr/sbin/ip", "/sbin/ip", "/usr/bin/ip", "/bin/ip"});
  return ip;
}

inline test::CommandResult ip(std::vector<std::string> args) {
  args.insert(args.begin(), ip_bin());
  return run_command(args);
}

// Namespaces left by an earlier run that was killed (ctest's timeout: no destructor ran): their
// processes are ended and the namespaces deleted, when the run that made them is gone.
inline void remove_stale_namespaces() {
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
  // The switch stops carrying multicast (no flooding to any port, as on a network without it):
  // discovery across hosts is then by unicast only. Empty when done, else why not.
  std::string block_multicast() {
    for (int i = 0; i < static_cast<int>(hosts_.size()); ++i)
      if (auto why = run_ip({"-n", sw_, "link", "set", port_name(i), "type", "bridge_slave", "mcast_flood", "off"}); !why.empty())
        return why;
    return {};
  }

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

// `rdip monitor --once` in namespace ns with the bus options `bus`: KIND/KEY -> field -> value.
using Snapshot = std::map<std::string, std::map<std::string, double>>;
inline Snapshot monitor_once(const std::string& rdip, const std::string& ns, const std::vector<std::string>& bus,
                             std::string* raw = nullptr) {
  std::vector<std::string> argv = {ip_bin(), "netns", "exec", ns, rdip, "monitor", "--once", "--wait", "4"};
  for (const auto& a : bus) argv.push_back(a);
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

inline double get(const Snapshot& s, const std::string& who, const std::string& field) {
  const auto it = s.find(who);
  if (it == s.end() || !it->second.count(field)) return -1;
  return it->second.at(field);
}

inline double learner_updates(const Snapshot& s) {
  for (const auto& [who, f] : s)
    if (who.rfind("learner/", 0) == 0 && f.count("updates")) return f.at("updates");
  return -1;
}
inline double buffer_inserted(const Snapshot& s) {
  for (const auto& [who, f] : s)
    if (who.rfind("buffer/", 0) == 0 && f.count("inserted")) return f.at("inserted");
  return -1;
}

inline bool mapped_by_a_process(const std::string& name) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/proc", ec)) {
    const std::string pid = e.path().filename().string();
    if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
    if (read_file("/proc/" + pid + "/maps").find("/dev/shm/" + name) != std::string::npos) return true;
  }
  return false;
}

}  // namespace rdip::netns
