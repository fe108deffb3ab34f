// For the training plane's end-to-end tests (plane_e2e_test.cpp, plane_buffer_test.cpp): a fresh
// folder per test and a child process whose stdout and stderr go to one file, stopped in order
// (SIGTERM, then SIGKILL after 60 s) when destroyed, so that no service outlives a failed test.
#pragma once

#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "test_util/run_command.h"

extern char** environ;

namespace rdip::test {

// A fresh folder under the test temporary directory, nothing in it: plane_e2e_NAME.
inline std::string fresh_dir(const std::string& name) {
  const std::string d = testing::TempDir() + "plane_e2e_" + name;
  std::filesystem::remove_all(d);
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
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return -1;
  }
  void signal(int sig) const { ::kill(pid_, sig); }

 private:
  pid_t pid_ = -1;
  std::string out_;
};

}  // namespace rdip::test
