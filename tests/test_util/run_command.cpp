#include "test_util/run_command.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <thread>
#include <filesystem>
#include <fstream>
#include <iterator>

extern char** environ;

namespace rdip::test {

namespace {

struct Fd {
  int fd;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

// An unlinked temporary file: the child writes to it, the parent reads it back. Files rather
// than pipes, so that a chatty child can never block on a full pipe the parent is not reading.
int anonymous_file() {
  std::string path = (std::filesystem::temp_directory_path() / "rdip_run_XXXXXX").string();
  const int fd = ::mkstemp(path.data());
  if (fd >= 0) ::unlink(path.c_str());
  return fd;
}

std::string read_all(int fd) {
  std::string text;
  char buf[4096];
  ::lseek(fd, 0, SEEK_SET);
  for (ssize_t n; (n = ::read(fd, buf, sizeof buf)) > 0;)
    text.append(buf, static_cast<std::size_t>(n));
  return text;
}

CommandResult failed_to_start(const std::string& why) { return {127, "", "run_command: " + why}; }

}  // namespace

CommandResult run_command(const std::vector<std::string>& argv) {
  const Fd out{anonymous_file()}, err{anonymous_file()}, in{::open("/dev/null", O_RDONLY)};
  if (out.fd < 0 || err.fd < 0 || in.fd < 0)
    return failed_to_start(std::string("cannot create capture files: ") + std::strerror(errno));

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, in.fd, STDIN_FILENO);
  posix_spawn_file_actions_adddup2(&actions, out.fd, STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, err.fd, STDERR_FILENO);
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid;
  const int spawn_error = ::posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawn_error != 0)
    return failed_to_start("cannot start '" + argv[0] + "': " + std::strerror(spawn_error));

  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return {WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), read_all(out.fd),
          read_all(err.fd)};
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  for (std::size_t start = 0; start < text.size();) {
    std::size_t nl = text.find('\n', start);
    if (nl == std::string::npos) nl = text.size();
    lines.push_back(text.substr(start, nl - start));
    start = nl + 1;
  }
  return lines;
}

std::string without_column(const std::string& text, std::size_t column) {
  std::string out;
  for (const std::string& line : split_lines(text)) {
    std::vector<std::string> f(1);
    for (char ch : line) {
      if (ch == ',')
        f.emplace_back();
      else
        f.back().push_back(ch);
    }
    for (std::size_t i = 0; i < f.size(); ++i)
      if (i != column) out += f[i] + ",";
    out += "\n";
  }
  return out;
}

bool eventually(const std::function<bool()>& done, std::chrono::milliseconds limit,
                std::chrono::milliseconds poll) {
  const auto deadline = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < deadline) {
    if (done()) return true;
    std::this_thread::sleep_for(poll);
  }
  return done();
}

}  // namespace rdip::test
