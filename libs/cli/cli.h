// What every `rdip` subcommand shares: its exit statuses and its one-line error reports, so that
// scripts can tell bad input (2) from a run that went wrong (3) or output that could not be
// written (1) without parsing messages.
#pragma once

#include <CLI/CLI.hpp>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <functional>
#include <optional>
#include <string>
#include <string_view>

#include "core/command_line.h"
#include "core/format.h"

namespace rdip::cli {

enum ExitCode : int {
  kOk = 0,
  kOutputFailed = 1,      // the output could not be written (disk full, no such directory, ...)
  kBadInput = 2,          // anything wrong with the command line or the files it names
  kSimulationFailed = 3,  // the state went non-finite, or the integrator gave up
  kRunFailed = 3,         // the same status for a run on a rig (rdip record): no data, a refusal
};

// What a long subcommand (demos, distill, finetune) gives StopOnSignal (core/stop_signal.h): SIGINT
// or SIGTERM sets the flag, and the command stops at its next safe point and writes what it has.
struct StopFlag {
  std::atomic<bool> flag{false};
  void stop() { flag.store(true); }
};

// Prints "WHO: MESSAGE" on stderr as exactly one line (line breaks inside MESSAGE, as some
// CLI11 messages have, become "; "), so that logs and tests can rely on one line per error.
inline void report_error(std::string_view who, std::string_view message) {
  std::string line(who);
  line += ": ";
  for (std::size_t i = 0; i < message.size(); ++i) {
    if (message[i] != '\n') {
      line += message[i];
    } else if (i + 1 < message.size()) {
      line += "; ";
    }
  }
  std::fprintf(stderr, "%s\n", line.c_str());
}

// The numeric option checks (finite_number, finite_at_least, in_range, above, interval) and whole_number():
// core/command_line.h.
using rdip::above;
using rdip::as_float;
using rdip::finite_at_least;
using rdip::finite_number;
using rdip::in_range;
using rdip::interval;
using rdip::whole_number;

}  // namespace rdip::cli
