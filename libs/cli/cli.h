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

// The parse a binary of subcommands (rdip, rdip-lab) ends its main with: each subcommand runs
// from inside it and sets `exit_code`, which is returned. --help and --version print and give 0;
// a parse error is one line naming the subcommand being parsed ("rdip sim: ...") and 2; so is no
// subcommand at all (checked here rather than with require_subcommand(), whose message would also
// answer a mistyped subcommand, which CLI11 reports as an unexpected argument).
inline int run_subcommands(CLI::App& app, int argc, char** argv, const int& exit_code) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);
    std::string who = app.get_name();
    for (const CLI::App* sub : app.get_subcommands()) who += " " + sub->get_name();
    report_error(who, std::string(e.what()) + " (see " + who + " --help)");
    return kBadInput;
  }
  if (app.get_subcommands().empty()) {
    report_error(app.get_name(), "give a subcommand (see " + app.get_name() + " --help)");
    return kBadInput;
  }
  return exit_code;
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
