// hardware_bridge: the only process that talks to the rig (hardware_bridge.h). The rig link is
// authenticated (--link-key FILE: HMAC-SHA256, docs/rig_protocol.md) unless --insecure-link says
// explicitly that it is not. DDS-Security (docs/security.md) is required: the bridge joins as its
// identity (--security DIR) or, only when told so, without (--insecure). At exit the summary is
// one JSON line on stdout.
// Exit status (docs/services.md): 0 stopped by a signal or --duration; 2 bad input (one line,
// before anything starts); 3 a failure (the socket or DDS could not be set up).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <string>
#include <vector>

#include <sched.h>  // CPU_SETSIZE

#include "core/command_line.h"
#include "core/format.h"
#include "core/service_main.h"
#include "model/params.h"
#include "rig_protocol/encoders.h"
#include "rig_protocol/link_key.h"
#include "config.h"
#include "hardware_bridge.h"
#include "cli/observer_options.h"
#include "cli/security_options.h"

int main(int argc, char** argv) {
  using namespace rdip;
  using namespace rdip::bridge;
  const auto bad_config = [](const std::string& what) { return service::bad_input("hardware_bridge", what); };
  Config c;
  // Each option's own bounds are checked as it is parsed (the error names the flag); those of one
  // option against another after the parse; Config::validate() stays behind them.
  CLI::App app{"RDIP hardware bridge: rig UDP <-> Cyclone DDS at 1 kHz", "hardware_bridge"};
  app.add_option("--bind", c.bind, "local address");
  app.add_option("--port", c.port, "local UDP port (0: any)")->check(in_range(0, 65535));
  app.add_option("--rig-ip", c.rig_ip, "rig address");
  app.add_option("--rig-port", c.rig_port, "rig UDP port")->check(in_range(1, 65535));
  app.add_option("--link-key", c.link_key, "the rig link's pre-shared key file (64 hex digits, mode 0600; "
                 "docs/rig_protocol.md)");
  app.add_flag("--insecure-link", c.insecure_link, "run the rig link unauthenticated (no --link-key)");
  app.add_option("--domain", c.domain, "DDS domain")->check(in_range(0, 232));
  app.add_option("--topic-prefix", c.topic_prefix, "DDS topic prefix");
  app.add_option("--rig", c.rig_name, "rig name (DDS key)")->check(text_length(1, 32));
  app.add_option("--period-ms", c.period_ms, "loop period [ms]")->check(in_range(0.1, 100));
  app.add_option("--state-deadline-ms", c.state_deadline_ms, "offered DEADLINE of State [ms]")->check(above(0));
  app.add_option("--command-deadline-ms", c.command_deadline_ms, "requested DEADLINE of Command [ms]")->check(above(0));
  app.add_option("--slow-write-us", c.slow_write_us,
                 "a DDS write from the loop taking longer is counted slow (state_write_slow in BridgeStats) [us]")
      ->capture_default_str()
      ->check(in_range(0.0, 1e6));
  app.add_option("--rate-window", c.rate_window,
                 "samples in the rate difference (difference, compensated; and the safety governor's arm speed, "
                 "whatever the estimate)")
      ->check(in_range(1, rig::RateEstimator::kMaxWindow - 1));
  app.add_option("--rate-estimator", c.rate_estimator,
                 "rates by: difference (windowed backward difference), compensated (its lag removed by the "
                 "model) or observer (model-based, --observer-bandwidth)")
      ->capture_default_str()
      ->check(CLI::IsMember({"difference", "compensated", "observer"}));
  cli::ObserverFlags observer_flags;
  cli::add_observer_options(app, c.observer, observer_flags, "");
  std::string params_file;
  std::vector<std::string> sets;
  app.add_option("--params", params_file, "the model of the rate estimate (YAML, libs/model format; default Table 2)");
  app.add_option("--set", sets, "NAME=VALUE: a model parameter of the rate estimate; repeatable");
  app.add_option("--u-max", c.safety.u_max, "arm acceleration limit [rad/s^2]")->check(interval(0, 1000, "(]"));
  app.add_option("--max-arm-speed", c.safety.max_arm_speed, "arm speed trip [rad/s]")->check(above(0));
  app.add_option("--stop-decel", c.safety.stop_decel, "ramp-to-rest deceleration [rad/s^2]")->check(above(0));
  // Given in ms, kept in seconds (SafetyConfig): converted after the parse.
  double stale_timeout_ms = c.safety.stale_timeout * 1e3, link_timeout_ms = c.safety.link_timeout * 1e3;
  app.add_option("--stale-timeout-ms", stale_timeout_ms, "stale command timeout [ms]")->check(above(0));
  app.add_option("--link-timeout-ms", link_timeout_ms, "telemetry timeout [ms]")->check(above(0));
  app.add_flag("!--no-realtime", c.realtime, "do not request SCHED_FIFO + mlockall");
  app.add_option("--priority", c.priority, "SCHED_FIFO priority")->check(in_range(1, 99));  // Linux's SCHED_FIFO range
  app.add_option("--cpu", c.cpu, "pin the 1 kHz loop to this CPU (-1: not pinned)")->check(in_range(-1, CPU_SETSIZE - 1));
  app.add_flag("--autostart", c.autostart, "ACTIVATE at start");
  app.add_option("--duration", c.duration, "stop after this many seconds (0: until a signal)")->check(finite_at_least(0));
  cli::SecurityOptions security;
  security.add_to(app, "bridge");
  if (auto exit_status = rdip::parse_command_line(app, argc, argv, "hardware_bridge")) return *exit_status;
  c.safety.stale_timeout = stale_timeout_ms / 1e3;
  c.safety.link_timeout = link_timeout_ms / 1e3;
  if (!c.realtime && app.get_option("--priority")->count() > 0)
    return bad_config("--priority takes effect only without --no-realtime");
  if (!observer_flags.given.empty() && c.rate_estimator != "observer")
    return bad_config(observer_flags.given + " takes effect only with --rate-estimator observer, not " + c.rate_estimator);
  if (!(c.state_deadline_ms >= c.period_ms))
    return bad_config("--state-deadline-ms (" + format_number(c.state_deadline_ms) + ") must be >= --period-ms (" +
                      format_number(c.period_ms) + ")");
  if (!(c.safety.stop_decel <= c.safety.u_max))
    return bad_config("--stop-decel (" + format_number(c.safety.stop_decel) + ") must be <= --u-max (" +
                      format_number(c.safety.u_max) + ")");
  if (auto p = model::params_from_options(params_file, sets, c.params); p)
    c.params = *p;
  else
    return bad_config(p.message());
  if (auto p = c.validate(); !p.empty()) return bad_config(join_problems(p));
  if (auto p = rig::link_security_problem(c.link_key, c.insecure_link); !p.empty()) return bad_config(p);
  if (!c.insecure_link) {
    auto k = rig::read_link_key(c.link_key);
    if (!k) return bad_config(k.message());
    c.key = *k;
  }
  if (auto p = security.problem(true); !p.empty()) return bad_config(p);
  if (auto st = security.check(); !st) return bad_config(st.message());
  c.security = security.files();
  return service::create_run_report<HardwareBridge>(
      "hardware_bridge", [&] { return HardwareBridge::create(c); },
      [](const Summary& s) {
        std::printf("%s\n", json_text(summary_json(s)).c_str());
        std::fflush(stdout);
        return service::kDone;
      });
}
