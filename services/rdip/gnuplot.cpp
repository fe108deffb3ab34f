#include "gnuplot.h"

#include <spawn.h>
#include <sys/wait.h>

#include <cstdio>

extern char** environ;

namespace rdip::cli {

bool run_gnuplot(const std::string& script, const std::string& who, const std::string& output) {
  std::remove(output.c_str());
  std::string gnuplot = "gnuplot", path = script;
  char* argv[] = {gnuplot.data(), path.data(), nullptr};
  pid_t pid;
  int status = 0;
  if (posix_spawnp(&pid, "gnuplot", nullptr, nullptr, argv, environ) != 0 || waitpid(pid, &status, 0) != pid ||
      !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::remove(output.c_str());  // nor half of one
    std::fprintf(stderr, "%s: warning: gnuplot failed; no %s\n", who.c_str(), output.c_str());
    return false;
  }
  return true;
}

}  // namespace rdip::cli
