// services/scenario_runner: plays a scenario (scenarios/*.yaml, scenario.h) against a hardware
// bridge (in front of the virtual rig or the real one) over Cyclone DDS: places the rig (virtual
// rig: a set-state disturbance, seen in the State before going on), ACTIVATEs the bridge, places
// it again and sends the first target (scenarios/README.md), fires the scenario's events on time,
// records the State stream, DEACTIVATEs the bridge and evaluates the checks on the recording;
// write_report() then writes report.json, run.csv and plot.png (theta, alpha, beta, u over time,
// like the paper's Figs. 8-9; needs gnuplot) into Config::out. The service skeleton of every
// service: docs/services.md.
// Errors: create() when a DDS entity cannot be made; run() when the run could not be made (no
// State from the bridge, the rig never showed the initial state, the bridge never became
// ACTIVE); write_report() when a file could not be written (each file appears whole or not at
// all; a run's files replace the last run's, none of which stays beside them).
// Thread-safety: run() on one thread; stop() from any thread or a signal handler (an atomic flag:
// the run ends early and is reported as far as it went).
#pragma once

#include <atomic>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/result.h"
#include "security/files.h"
#include "scenario.h"

namespace rdip::scenario {

struct Config {
  std::string scenario;
  std::string out = "out/scenario";
  int domain = 60;
  std::string topic_prefix = "rdip/rt";
  std::string rig_name = "rig0";
  bool virtual_rig = true;  // send the initial state as a set-state disturbance
  bool activate = true;     // ACTIVATE the bridge before the run, DEACTIVATE after
  double wait = 10.0;       // seconds to wait for the bridge's State
  double settle = 0.3;      // after placing the rig: hold + release time before t = 0 [s]
  bool plot = true;
  std::optional<security::SecurityFiles> security;  // DDS-Security (docs/security.md); none: without

  std::vector<std::string> validate() const {
    std::vector<std::string> p;
    if (scenario.empty()) p.push_back("give a scenario file (--scenario)");
    if (domain < 0 || domain > 232) p.push_back("domain must be 0..232");
    if (!(wait > 0)) p.push_back("wait must be > 0 s");
    if (!(settle >= 0)) p.push_back("settle must be >= 0 s");
    return p;
  }
};

struct RunSummary {
  std::vector<Sample> run;             // the State stream from t = 0
  std::vector<CheckResult> results;    // the scenario's checks, then "bridge stays ACTIVE"
  bool passed = false;                 // every one of them
};

class ScenarioRunner {
 public:
  static Result<std::unique_ptr<ScenarioRunner>> create(const Config& config, Scenario scenario);
  ~ScenarioRunner();
  Result<RunSummary> run();
  void stop() { stop_.store(true); }

  struct Impl;

 private:
  explicit ScenarioRunner(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
  std::atomic<bool> stop_{false};
};

// report.json, run.csv and, with config.plot, plot.png (a failed gnuplot is a warning on
// stderr) into config.out.
Status write_report(const Config& config, const Scenario& scenario, const RunSummary& summary);

}  // namespace rdip::scenario
