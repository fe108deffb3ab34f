// scenario_runner: plays a scenario (scenarios/*.yaml) against a hardware bridge and checks the
// result (scenario_runner.h); the report (report.json, run.csv, plot.png) goes into --out, made
// and checked before the rig moves (a run cannot be played again), and each check's PASS or FAIL
// to stdout.
// Exit status (docs/services.md): 0 every check passed; 1 a check failed; 2 bad input: an option
// or the scenario file (one line, before anything starts); 3 the run could not be made (DDS, no
// State from the bridge, the bridge never became ACTIVE); 4 the report could not be written.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <string>

#include "core/binary_io.h"
#include "core/command_line.h"
#include "core/service_main.h"
#include "scenario_runner.h"
#include "cli/security_options.h"

int main(int argc, char** argv) {
  using namespace rdip;
  using namespace rdip::scenario;
  const auto bad_input = [](const std::string& what) { return service::bad_input("scenario_runner", what); };
  Config c;
  CLI::App app{"Plays a scenario against a hardware bridge and checks the result", "scenario_runner"};
  app.add_option("scenario,--scenario", c.scenario, "scenario file (YAML)");
  app.add_option("--out", c.out, "report folder");
  app.add_option("--domain", c.domain, "DDS domain")->check(in_range(0, 232));
  app.add_option("--topic-prefix", c.topic_prefix, "DDS topic prefix");
  app.add_option("--rig", c.rig_name, "rig name (DDS key)");
  app.add_flag("!--real-rig", c.virtual_rig, "a real rig: no set-state disturbance");
  app.add_flag("!--no-activate", c.activate, "do not ACTIVATE/DEACTIVATE the bridge");
  app.add_option("--wait", c.wait, "seconds to wait for the bridge")->check(positive());
  app.add_flag("!--no-plot", c.plot, "skip plot.png");
  cli::SecurityOptions security;
  security.add_to(app, "runner");
  if (auto exit_status = rdip::parse_command_line(app, argc, argv, "scenario_runner")) return *exit_status;
  if (auto p = security.problem(false); !p.empty()) {
    return bad_input(p);
  }
  if (auto st = security.check(); !st) {
    return bad_input(st.message());
  }
  c.security = security.files();
  if (auto p = c.validate(); !p.empty()) {
    return bad_input(join_problems(p));
  }
  auto s = load_scenario(c.scenario);
  if (!s) {
    return bad_input(s.message());
  }
  // The report folder, made and checked before the rig moves (a run cannot be played again).
  std::error_code ec;
  std::filesystem::create_directories(c.out, ec);
  const Status writable = ec || !std::filesystem::is_directory(c.out) ? Status(Error{ec ? ec.message() : "not a folder"})
                                                                       : can_write_beside(c.out + "/report.json");
  if (!writable) {
    return bad_input("--out '" + c.out + "' is not a folder that can be made or written: " + writable.message());
  }
  const Scenario& played = *s;
  return service::create_run_report<ScenarioRunner>(
      "scenario_runner", [&] { return ScenarioRunner::create(c, *s); },
      [&](const RunSummary& sum) {
        if (Status st = write_report(c, played, sum); !st)
          return service::say("scenario_runner", st.message(), service::kReportNotWritten);
        for (const auto& r : sum.results)
          std::printf("%s  %s: %s\n", r.passed ? "PASS" : "FAIL", r.name.c_str(), r.detail.c_str());
        std::printf("%s: %s (%zu samples, report in %s)\n", played.name.c_str(), sum.passed ? "passed" : "FAILED",
                    sum.run.size(), c.out.c_str());
        return sum.passed ? service::kDone : service::kChecksFailed;
      });
}
