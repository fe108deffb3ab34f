// The end of every service's main (docs/services.md, "The skeleton"): the exit codes the seven
// services share, and create -> run -> report with SIGINT and SIGTERM calling the service's
// stop() (core/stop_signal.h). Header-only.
#pragma once

#include <cstdio>
#include <string>
#include <string_view>
#include <utility>

#include "core/stop_signal.h"

namespace rdip::service {

// Exit codes (docs/services.md, "Exit codes").
inline constexpr int kDone = 0;      // done, or stopped by a signal or by its own limit
inline constexpr int kBadInput = 2;  // refused before it ran: one line on stderr naming what
inline constexpr int kFailed = 3;    // a failure once the input was accepted: setting up or running
// The scenario runner's two extras: a check failed; the report could not be written.
inline constexpr int kChecksFailed = 1;
inline constexpr int kReportNotWritten = 4;

// "WHO: WHAT" on stderr; returns `code`.
inline int say(std::string_view who, const std::string& what, int code) {
  std::fprintf(stderr, "%.*s: %s\n", static_cast<int>(who.size()), who.data(), what.c_str());
  return code;
}
inline int bad_input(std::string_view who, const std::string& what) { return say(who, what, kBadInput); }
inline int failed(std::string_view who, const std::string& what) { return say(who, what, kFailed); }

// The skeleton's last steps. The signal handlers are installed first, so that a signal during
// create() stops the service as soon as it exists (stop_signal.h). `create()` returns
// Result<std::unique_ptr<Service>>; its error is one line and `create_failed`. Service::run()
// returns Result<Summary>; its error is one line and kFailed; `report(summary)` writes the
// summary and returns the exit code.
template <class Service, class Create, class Report>
int create_run_report(std::string_view who, Create&& create, Report&& report, int create_failed = kFailed) {
  using Signals = StopOnSignal<Service>;
  Signals::install();
  auto service = std::forward<Create>(create)();
  if (!service) return say(who, service.message(), create_failed);
  Signals::attach(service->get());
  auto summary = (*service)->run();
  Signals::detach();
  if (!summary) return failed(who, summary.message());
  return std::forward<Report>(report)(*summary);
}

}  // namespace rdip::service
