// virtual_rig: the emulated RDIP behind the rig's UDP protocol (virtual_rig.h). The link is
// authenticated (--link-key FILE: HMAC-SHA256, docs/rig_protocol.md) unless --insecure-link says
// explicitly that it is not. At exit the link's counters go to stderr.
// Exit status (docs/services.md): 0 stopped by a signal or --duration; 2 bad input (one line,
// before anything starts); 3 a failure (the socket could not be bound, DDS could not be set up).
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <sched.h>  // CPU_SETSIZE

#include "core/command_line.h"
#include "core/service_main.h"
#include "model/params.h"
#include "rig_protocol/link_key.h"
#include "virtual_rig.h"
#include "cli/security_options.h"

int main(int argc, char** argv) {
  using namespace rdip;
  using namespace rdip::virtual_rig;
  const auto fail_config = [](const std::string& what) { return service::bad_input("virtual_rig", what); };
  Config c;
  std::vector<std::string> sets;
  std::string params_file, x0;
  // Each option's own bounds are checked as it is parsed (the error names the flag);
  // Config::validate() stays behind them.
  CLI::App app{"Emulated RDIP behind the rig UDP protocol", "virtual_rig"};
  app.add_option("--bind", c.bind, "address to listen on");
  app.add_option("--port", c.port, "UDP port for command packets")->check(in_range(1, 65535));
  app.add_option("--domain", c.domain, "DDS domain for the disturbance topic")->check(in_range(0, 232));
  app.add_option("--topic-prefix", c.topic_prefix, "DDS topic prefix");
  app.add_option("--rig", c.rig_name, "rig name (DDS key)");
  app.add_option("--link-key", c.link_key, "the link's pre-shared key file (64 hex digits, mode 0600; "
                 "docs/rig_protocol.md)");
  app.add_flag("--insecure-link", c.insecure_link, "run the link unauthenticated (no --link-key)");
  app.add_flag("!--no-dds", c.dds, "do not subscribe to disturbances");
  app.add_option("--params", params_file, "true plant parameters (YAML, libs/model format)");
  app.add_option("--set", sets, "NAME=VALUE: parameter error on the true plant");
  // At most RigSim::kMaxLatency cycles of rig.dt (1 ms); rounded to whole cycles after the parse.
  app.add_option("--latency-ms", c.latency_ms, "command latency [ms]")
      ->check(in_range(0, RigSim::kMaxLatency * c.rig.dt * 1e3));
  app.add_option("--count-noise", c.rig.count_noise, "encoder noise std-dev [counts]")->check(in_range(0, 100));
  app.add_option("--velocity-gain", c.rig.velocity_gain, "arm velocity loop gain [1/s]")->check(finite_at_least(0));
  app.add_option("--trip-speed", c.rig.trip_speed, "rig arm-speed protection [rad/s]")->check(finite_at_least(0));
  app.add_option("--x0", x0, "initial state theta,alpha,beta,dtheta,dalpha,dbeta");
  app.add_option("--seed", c.rig.seed, "noise seed")->check(whole_number());
  app.add_option("--duration", c.duration, "stop after this many seconds (0: run until a signal)")
      ->check(finite_at_least(0));
  app.add_option("--hold-ms", c.hold_cycles, "set-state hold time [ms at 1 kHz]")->check(whole_number());
  app.add_flag("--realtime", c.realtime, "SCHED_FIFO + mlockall");
  app.add_option("--cpu", c.cpu, "pin the 1 kHz loop to this CPU (-1: not pinned)")->check(in_range(-1, CPU_SETSIZE - 1));
  cli::SecurityOptions security;
  security.add_to(app, "rig");
  if (auto exit_status = rdip::parse_command_line(app, argc, argv, "virtual_rig")) return *exit_status;
  if (auto p = security.problem(false); !p.empty()) return fail_config(p);
  if (auto st = security.check(); !st) return fail_config(st.message());
  c.security = security.files();
  auto params = model::params_from_options(params_file, sets, c.rig.params);
  if (!params) return fail_config(params.message());
  c.rig.params = *params;
  if (!x0.empty()) {
    double v[6];
    if (std::sscanf(x0.c_str(), "%lf,%lf,%lf,%lf,%lf,%lf", &v[0], &v[1], &v[2], &v[3], &v[4], &v[5]) != 6)
      return fail_config("--x0 needs six comma-separated numbers");
    for (double x : v)
      if (!std::isfinite(x)) return fail_config("--x0 needs six finite numbers, got " + x0);
    c.rig.initial = {v[0], v[1], v[2], v[3], v[4], v[5]};
  }
  c.rig.latency_cycles = static_cast<int>(std::lround(c.latency_ms * 1e-3 / c.rig.dt));
  if (auto p = c.validate(); !p.empty()) return fail_config(join_problems(p));
  if (auto p = rig::link_security_problem(c.link_key, c.insecure_link); !p.empty()) return fail_config(p);
  if (!c.insecure_link) {
    auto k = rig::read_link_key(c.link_key);
    if (!k) return fail_config(k.message());
    c.key = *k;
  }
  return service::create_run_report<VirtualRig>(
      "virtual_rig", [&] { return VirtualRig::create(c); },
      [](const Summary& s) {
        const rig::LinkCounters& n = s.link;
        // "malformed" counts every packet refused by its content (framing, CRC, tag, range).
        std::fprintf(stderr,
                     "virtual_rig: %llu packets received, %llu malformed, %llu bad tag, %llu foreign, %llu out of "
                     "order, %llu sequence jumps, %llu lost, %llu overruns, link %s\n",
                     static_cast<unsigned long long>(n.packets),
                     static_cast<unsigned long long>(n.malformed + n.bad_checksum + n.bad_tag),
                     static_cast<unsigned long long>(n.bad_tag), static_cast<unsigned long long>(n.foreign),
                     static_cast<unsigned long long>(n.out_of_order), static_cast<unsigned long long>(n.jumps),
                     static_cast<unsigned long long>(n.lost), static_cast<unsigned long long>(s.overruns),
                     s.authenticated ? "authenticated" : "insecure");
        return service::kDone;
      });
}
