// virtual_rig: the emulated RDIP behind the rig's UDP protocol (docs/rig_protocol.md), for the
// hardware bridge, tests and the scenario runner. Receives command packets on --bind:--port,
// answers with telemetry at 1 kHz to the bridge it paired with (the sender of the first valid
// command, until it is silent for the command timeout), and takes disturbances (impulses,
// set-state) from the DDS topic "<prefix>/disturbance". The link is authenticated (--link-key
// FILE: HMAC-SHA256, docs/rig_protocol.md) unless --insecure-link says explicitly that it is not.
// Exit codes: 0 stopped by a signal or --duration, 2 bad configuration, 1 failure.
#include <CLI/CLI.hpp>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include <sched.h>  // CPU_SETSIZE

#include "core/command_line.h"
#include "control/rt_loop.h"
#include "cyclone/rt_topics.h"
#include "shared/security_options.h"
#include "model/params.h"
#include "rig_protocol/link.h"
#include "rig_protocol/link_key.h"
#include "rig_protocol/udp.h"
#include "services/virtual_rig/rig_sim.h"

namespace rdip::virtual_rig {
namespace {

struct Config {
  RigOptions rig;
  std::string bind = "127.0.0.1";
  int port = 47110;
  int domain = 60;
  std::string topic_prefix = "rdip/rt";
  std::string rig_name = "rig0";
  bool dds = true;            // subscribe to disturbances
  double latency_ms = 0.0;    // converted to rig.latency_cycles
  double duration = 0.0;      // seconds; 0: until a signal
  bool realtime = false;
  int hold_cycles = 100;      // a set-state disturbance holds the rig this long before release
  std::string link_key;       // the link's key file (docs/rig_protocol.md, "Key file")
  bool insecure_link = false; // explicitly unauthenticated
  std::optional<rig::LinkKey> key;  // read from link_key by main
  std::optional<security::SecurityFiles> security;  // DDS-Security (docs/security.md); none: without

  std::vector<std::string> validate() const {
    auto p = rig.validate();
    if (port < 1 || port > 65535) p.push_back("port must be 1..65535");
    if (domain < 0 || domain > 232) p.push_back("domain must be 0..232");
    if (!(duration >= 0)) p.push_back("duration must be >= 0");
    if (!(latency_ms >= 0)) p.push_back("latency must be >= 0 ms");
    return p;
  }
};

class VirtualRigService {
 public:
  VirtualRigService(const Config& c, rig::UdpSocket sock)
      : c_(c), sock_(std::move(sock)), sim_(c.rig),
        key_(c.key ? std::optional<rig::HmacSha256>(std::in_place, *c.key) : std::nullopt),
        // The bridge's endpoint is paired, and may change after the rig's command timeout.
        link_(key_ ? &*key_ : nullptr, rig::Endpoint{},
              static_cast<std::int64_t>(c.rig.command_timeout_cycles * c.rig.dt * 1e9)) {}

  Status init_dds() {
    if (!c_.dds) return Status::Ok();
    auto p = cyclone::Participant::create(c_.domain, c_.security);
    if (!p) return p.status();
    participant_.emplace(std::move(*p));
    cyclone::RtTopicNames names{c_.topic_prefix};
    auto t = cyclone::Topic::create(*participant_, &rdip_rt_Disturbance_desc, names.disturbance());
    if (!t) return t.status();
    topic_.emplace(std::move(*t));
    auto r = cyclone::Reader<rdip_rt_Disturbance>::create(*participant_, *topic_, cyclone::qos::event());
    if (!r) return r.status();
    reader_.emplace(std::move(*r));
    return Status::Ok();
  }

  int run(std::atomic<bool>& stop) {
    control::PeriodicTimer timer(static_cast<std::int64_t>(c_.rig.dt * 1e9));
    const std::int64_t t0 = control::monotonic_ns();
    const auto limit = static_cast<std::uint64_t>(c_.duration / c_.rig.dt);
    rig::Buffer buf;
    for (std::uint64_t k = 0; !stop.load(std::memory_order_relaxed); ++k) {
      if (limit > 0 && k >= limit) break;
      rig::Endpoint from;
      const std::int64_t now = control::monotonic_ns();
      for (long n; (n = sock_.recv(buf, from)) >= 0;) {
        rig::CommandPacket cmd;
        if (link_.receive(buf, n, from, now, cmd)) sim_.receive(cmd);
      }
      poll_disturbances();
      // The rig's clock is its sample clock: t0 + k * dt.
      const rig::TelemetryPacket t = sim_.step(t0 + static_cast<std::int64_t>((k + 1) * c_.rig.dt * 1e9));
      const std::size_t n = rig::encode(t, buf, key_ ? &*key_ : nullptr);
      if (link_.peer().valid) sock_.send({buf.data(), n}, link_.peer());
      timer.wait();
    }
    const rig::LinkCounters n = link_.counters();
    // "malformed" counts every packet refused by its content (framing, CRC, tag, range).
    std::fprintf(stderr,
                 "virtual_rig: %llu packets received, %llu malformed, %llu bad tag, %llu foreign, %llu out of "
                 "order, %llu sequence jumps, %llu lost, %llu overruns, link %s\n",
                 static_cast<unsigned long long>(n.packets),
                 static_cast<unsigned long long>(n.malformed + n.bad_checksum + n.bad_tag),
                 static_cast<unsigned long long>(n.bad_tag), static_cast<unsigned long long>(n.foreign),
                 static_cast<unsigned long long>(n.out_of_order), static_cast<unsigned long long>(n.jumps),
                 static_cast<unsigned long long>(n.lost), static_cast<unsigned long long>(timer.overruns()),
                 key_ ? "authenticated" : "insecure");
    return 0;
  }

 private:
  void poll_disturbances() {
    if (!reader_) return;
    rdip_rt_Disturbance d;
    while (reader_->take_one(d)) {
      if (c_.rig_name != d.rig) continue;
      if (d.kind == rdip_rt_DISTURBANCE_IMPULSE)
        sim_.impulse(d.dalpha, d.dbeta);
      else
        sim_.set_state({d.theta, d.alpha, d.beta, d.dtheta, d.dalpha, d.dbeta}, c_.hold_cycles);
    }
  }

  Config c_;
  rig::UdpSocket sock_;
  RigSim sim_;
  std::optional<rig::HmacSha256> key_;  // none on an --insecure-link
  rig::LinkReceiver link_;
  std::optional<cyclone::Participant> participant_;
  std::optional<cyclone::Topic> topic_;
  std::optional<cyclone::Reader<rdip_rt_Disturbance>> reader_;
};

int fail_config(const std::string& what) {
  std::fprintf(stderr, "virtual_rig: %s\n", what.c_str());
  return 2;
}

}  // namespace
}  // namespace rdip::virtual_rig

int main(int argc, char** argv) {
  using namespace rdip;
  using namespace rdip::virtual_rig;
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
  int cpu = -1;
  app.add_option("--cpu", cpu, "pin the 1 kHz loop to this CPU (-1: not pinned)")->check(in_range(-1, CPU_SETSIZE - 1));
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
  auto sock = rig::UdpSocket::bind(c.bind, c.port);
  if (!sock) return fail_config(sock.message());

  std::atomic<bool> stop{false};
  control::install_stop_signals(&stop);
  if (c.realtime)
    if (auto st = control::enable_realtime(80); !st)
      std::fprintf(stderr, "virtual_rig: warning: %s; running without real-time scheduling\n", st.message().c_str());
  VirtualRigService service(c, std::move(*sock));
  if (auto st = service.init_dds(); !st) {
    std::fprintf(stderr, "virtual_rig: %s\n", st.message().c_str());
    return 1;
  }
  if (cpu >= 0)
    if (auto st = control::pin_to_cpu(cpu); !st)
      std::fprintf(stderr, "virtual_rig: warning: %s; running unpinned\n", st.message().c_str());
  return service.run(stop);
}
