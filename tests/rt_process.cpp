#include "rt_process.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <ctime>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <regex>
#include <thread>

#include "security/files.h"

extern char** environ;

namespace rdip::test {

namespace {
int anonymous_file() {
  std::string path = (std::filesystem::temp_directory_path() / "rdip_rt_XXXXXX").string();
  const int fd = ::mkstemp(path.data());
  if (fd >= 0) ::unlink(path.c_str());
  return fd;
}
std::string read_all(int fd) {
  std::string text;
  char buf[4096];
  for (off_t off = 0;;) {
    const ssize_t n = ::pread(fd, buf, sizeof buf, off);
    if (n <= 0) break;
    text.append(buf, static_cast<std::size_t>(n));
    off += n;
  }
  return text;
}
}  // namespace

std::string make_link_key(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / "rdip_link_keys";
  std::filesystem::create_directories(dir);
  // The pid keeps a concurrent run of the same test (another checkout) off this file.
  const std::string path = (dir / (name + "." + std::to_string(::getpid()) + ".key")).string();
  std::random_device rd;
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string text;
  for (int i = 0; i < 64; ++i) text += kDigits[rd() % 16];
  text += "\n";
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  if (fd >= 0) {
    ::fchmod(fd, 0600);
    if (::write(fd, text.data(), text.size()) != static_cast<ssize_t>(text.size())) text.clear();
    ::close(fd);
  }
  return path;
}

void use_loopback_cyclone() {
  ::setenv("CYCLONEDDS_URI", "file://" RDIP_SOURCE_DIR "/deploy/cyclone/loopback.xml", 1);
}

const std::string& rt_security_dir() {
  static const std::string dir = [] {
    const std::string d = (std::filesystem::temp_directory_path() / ("rdip_rt_security_" + std::to_string(::getpid()))).string();
    std::filesystem::remove_all(d);
    security::InitOptions o;
    o.roles = {"bridge", "controller", "runner", "recorder", "observer", "rig"};
    if (Status st = security::init_folder(d, o, std::time(nullptr)); !st) std::fprintf(stderr, "rt_security_dir: %s\n", st.message().c_str());
    static const std::string removed = d;
    std::atexit([] { std::filesystem::remove_all(removed); });
    return d;
  }();
  return dir;
}

std::vector<std::string> secure_as(const std::string& role) { return {"--security", rt_security_dir(), "--identity", role}; }

double json_number(const std::string& json, const std::string& key) {
  std::smatch m;
  if (!std::regex_search(json, m, std::regex("\"" + key + "\": ([-0-9.e]+)"))) return -1;
  return std::stod(m[1]);
}

std::vector<std::string> cat(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

namespace {

std::vector<std::string> rig_argv(const std::string& domain, const std::string& prefix, int rig_port,
                                  const std::string& key, const std::vector<std::string>& args) {
  return cat(cat({RDIP_VIRTUAL_RIG, "--port", std::to_string(rig_port), "--domain", domain, "--topic-prefix", prefix,
                  "--link-key", key},
                 args),
             secure_as("rig"));
}

std::vector<std::string> bridge_argv(const std::string& domain, const std::string& prefix, int rig_port,
                                     const std::string& key, const std::vector<std::string>& args) {
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // the rig's socket first
  return cat(cat({RDIP_BRIDGE, "--rig-port", std::to_string(rig_port), "--port", std::to_string(rig_port + 1),
                  "--domain", domain, "--topic-prefix", prefix, "--link-key", key},
                 args),
             secure_as("bridge"));
}

}  // namespace

SecuredRigLink::SecuredRigLink(const std::string& key_name, const std::string& domain, const std::string& prefix,
                               int rig_port, const std::vector<std::string>& rig_args,
                               const std::vector<std::string>& bridge_args)
    : key(make_link_key(key_name)),
      rig(rig_argv(domain, prefix, rig_port, key, rig_args)),
      bridge(bridge_argv(domain, prefix, rig_port, key, bridge_args)) {}

Process::Process(const std::vector<std::string>& argv) {
  out_fd_ = anonymous_file();
  err_fd_ = anonymous_file();
  const int in = ::open("/dev/null", O_RDONLY);
  posix_spawn_file_actions_t a;
  posix_spawn_file_actions_init(&a);
  posix_spawn_file_actions_adddup2(&a, in, STDIN_FILENO);
  posix_spawn_file_actions_adddup2(&a, out_fd_, STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&a, err_fd_, STDERR_FILENO);
  std::vector<char*> args;
  for (const auto& s : argv) args.push_back(const_cast<char*>(s.c_str()));
  args.push_back(nullptr);
  if (::posix_spawn(&pid_, args[0], &a, nullptr, args.data(), environ) != 0) pid_ = -1;
  posix_spawn_file_actions_destroy(&a);
  ::close(in);
}

Process::~Process() {
  if (pid_ > 0) stop();
  if (out_fd_ >= 0) ::close(out_fd_);
  if (err_fd_ >= 0) ::close(err_fd_);
}

bool Process::running() {
  if (pid_ <= 0) return false;
  int status = 0;
  const pid_t r = ::waitpid(pid_, &status, WNOHANG);
  if (r == pid_) {
    exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    pid_ = -1;
    return false;
  }
  return true;
}

int Process::wait(double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (running() && std::chrono::steady_clock::now() < end)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  if (pid_ > 0) return stop();
  return exit_code_;
}

int Process::stop(double grace_s) {
  if (pid_ <= 0) return exit_code_;
  ::kill(pid_, SIGTERM);
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(grace_s);
  while (running() && std::chrono::steady_clock::now() < end)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  if (pid_ > 0) {
    ::kill(pid_, SIGKILL);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    exit_code_ = 128 + SIGKILL;
    pid_ = -1;
  }
  return exit_code_;
}

bool Process::signal(int sig) { return pid_ > 0 && ::kill(pid_, sig) == 0; }

int Process::kill() {
  if (pid_ <= 0) return exit_code_;
  ::kill(pid_, SIGKILL);
  int status = 0;
  ::waitpid(pid_, &status, 0);
  exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  pid_ = -1;
  return exit_code_;
}

std::string Process::out() const { return read_all(out_fd_); }
std::string Process::err() const { return read_all(err_fd_); }

}  // namespace rdip::test
