#include "monitor_command.h"
#include "core/format.h"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <thread>

#include "bus/cli.h"
#include "cli/cli.h"
#include "monitor.h"

namespace rdip::cli {

namespace {

constexpr const char* kWho = "rdip monitor";

struct MonitorArgs {
  bus::BusOptions bus;
  bool once = false;
  double wait_s = 10;
  double every_s = 1;
  double duration_s = 0;
  std::string csv;
  std::string run;  // --run: a make-policy run directory instead of the plane
};

std::atomic<bool> g_stop{false};
extern "C" void on_monitor_signal(int) { g_stop.store(true); }

// --run DIR: a make-policy run's view (DIR/status.txt, rewritten by the run at every step of
// its progress), printed whenever it changes (at most every --every seconds), or once.
int run_make_policy_monitor(const MonitorArgs& a) {
  const std::string path = a.run + "/status.txt";
  auto read = [&] {
    std::ifstream in(path);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  if (!std::filesystem::exists(path)) {
    report_error(kWho, "--run " + a.run + ": no status.txt there (not a make-policy run, or not started yet)");
    return kBadInput;
  }
  std::signal(SIGINT, on_monitor_signal);
  std::signal(SIGTERM, on_monitor_signal);
  const bool tty = ::isatty(STDOUT_FILENO);
  const auto t0 = std::chrono::steady_clock::now();
  std::string shown;
  while (!g_stop.load()) {
    const std::string now = read();
    if (now != shown || a.once) {
      if (tty && !a.once) std::fputs("\033[H\033[2J", stdout);
      std::fputs(now.c_str(), stdout);
      std::fflush(stdout);
      shown = now;
    }
    if (a.once || now.rfind("done", 0) == 0) break;  // a finished run's view does not change
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (a.duration_s > 0 && elapsed >= a.duration_s) break;
    std::this_thread::sleep_for(std::chrono::duration<double>(a.every_s));
  }
  return kOk;
}

int run_monitor(MonitorArgs a) {
  if (!a.run.empty()) return run_make_policy_monitor(a);
  a.bus.name = "rdip_monitor";
  if (auto p = a.bus.validate(); !p.empty()) {
    report_error(kWho, join_problems(p));
    return kBadInput;
  }
  std::ofstream csv;
  if (!a.csv.empty() && std::filesystem::exists(a.csv)) {  // appended to only when it is a monitor CSV
    std::ifstream in(a.csv);
    std::string header;
    std::getline(in, header);
    if (!header.empty() && header != PlaneMonitor::csv_header()) {
      report_error(kWho, "--csv '" + a.csv + "' is not a monitor CSV (its header differs): give another file");
      return kBadInput;
    }
  }
  if (!a.csv.empty()) {
    csv.open(a.csv, std::ios::app);
    if (!csv) {
      report_error(kWho, "cannot write '" + a.csv + "'");
      return kOutputFailed;
    }
    if (csv.tellp() == 0) csv << PlaneMonitor::csv_header() << "\n";
  }
  auto mon = PlaneMonitor::create(a.bus);
  if (!mon) {
    report_error(kWho, mon.message());
    return kBadInput;
  }
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  auto since = [&](clock::time_point t) { return std::chrono::duration<double>(clock::now() - t).count(); };
  std::signal(SIGINT, on_monitor_signal);
  std::signal(SIGTERM, on_monitor_signal);
  if (a.once) {
    // The latest of every publisher arrives at match (TRANSIENT_LOCAL); wait for the three kinds,
    // then a little longer for the other workers' discovery.
    while (!g_stop.load() && since(t0) < a.wait_s && !((*mon)->has("learner") && (*mon)->has("buffer") && (*mon)->has("worker")))
      (*mon)->poll(50);
    const auto t1 = clock::now();
    while (since(t1) < 1.0) (*mon)->poll(50);
    const auto r = (*mon)->reports();
    std::fputs(PlaneMonitor::view(r).c_str(), stdout);
    if (csv) csv << PlaneMonitor::csv_rows(since(t0), r);
    if (r.empty()) {
      report_error(kWho, "nothing heard within " + format_number(a.wait_s) + " s on domain " + std::to_string(a.bus.domain_id));
      return kSimulationFailed;
    }
    return kOk;
  }
  const bool tty = ::isatty(STDOUT_FILENO);
  auto last = clock::now();
  while (!g_stop.load() && (a.duration_s == 0 || since(t0) < a.duration_s)) {
    (*mon)->poll(50);
    if (since(last) < a.every_s) continue;
    last = clock::now();
    const auto r = (*mon)->reports();
    if (tty) std::fputs("\033[H\033[2J", stdout);
    std::printf("rdip monitor: domain %d, %.0f s\n%s", a.bus.domain_id, since(t0), PlaneMonitor::view(r).c_str());
    std::fflush(stdout);
    if (csv) csv << PlaneMonitor::csv_rows(since(t0), r) << std::flush;
  }
  return kOk;
}

}  // namespace

void add_monitor_command(CLI::App& app, int& exit_code) {
  auto a = std::make_shared<MonitorArgs>();
  CLI::App* c = app.add_subcommand("monitor", "Show the training plane's metrics (learner, buffer, workers), or a make-policy run's progress (--run)");
  c->footer("Output: one line per publisher, 'KIND NAME field=value ...'. Exit status: 0; 2 bad input; "
            "1 the CSV could not be written; 3 --once heard nothing.");
  bus::add_bus_options(*c, a->bus, "monitor");
  CLI::Option* once = c->add_flag("--once", a->once, "Print one snapshot and exit");
  c->add_option("--wait", a->wait_s, "With --once: seconds to wait for the learner, buffer and a worker")->check(above(0))
      ->capture_default_str()
      ->needs(once);
  c->add_option("--every", a->every_s, "Seconds between views (not with --once)")->check(above(0))->capture_default_str()->excludes(once);
  c->add_option("--duration", a->duration_s, "Stop after this many seconds (0: at Ctrl-C; not with --once)")->check(finite_at_least(0))
      ->capture_default_str()
      ->excludes(once);
  CLI::Option* csv = c->add_option("--csv", a->csv, "Append every view to this CSV file");
  c->add_option("--run", a->run, "Show a make-policy run's progress (its --out directory) instead of the plane's")
      ->excludes(csv);
  c->callback([a, c, &exit_code] {
    if (!a->run.empty())  // the plane's options say nothing about a run directory
      for (const CLI::Option* o : c->get_options())
        if (o->count() > 0 && o->get_name() != "--run" && o->get_name() != "--once" && o->get_name() != "--every" &&
            o->get_name() != "--duration") {
          report_error(kWho, o->get_name() + " is the plane's: it takes no effect with --run");
          exit_code = kBadInput;
          return;
        }
    exit_code = run_monitor(*a);
  });
}

}  // namespace rdip::cli
