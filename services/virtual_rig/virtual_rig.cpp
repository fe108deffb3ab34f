// The virtual rig's loop (virtual_rig.h): commands in, the emulated rig stepped, telemetry out.
#include "virtual_rig.h"

#include <cstdio>

#include "control/rt_loop.h"
#include "cyclone/rt_topics.h"
#include "rig_protocol/udp.h"

namespace rdip::virtual_rig {

struct VirtualRig::Impl {
  Impl(const Config& c, rig::UdpSocket sock)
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

  Summary run(const std::atomic<bool>& stop) {
    if (c_.realtime)
      if (auto st = control::enable_realtime(80); !st)
        std::fprintf(stderr, "virtual_rig: warning: %s; running without real-time scheduling\n", st.message().c_str());
    if (c_.cpu >= 0)
      if (auto st = control::pin_to_cpu(c_.cpu); !st)
        std::fprintf(stderr, "virtual_rig: warning: %s; running unpinned\n", st.message().c_str());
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
    return Summary{link_.counters(), timer.overruns(), key_.has_value()};
  }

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

VirtualRig::VirtualRig(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
VirtualRig::~VirtualRig() = default;

Result<std::unique_ptr<VirtualRig>> VirtualRig::create(const Config& config) {
  if (auto p = config.validate(); !p.empty()) return Error{"config: " + join_problems(p)};
  auto sock = rig::UdpSocket::bind(config.bind, config.port);
  if (!sock) return Error{sock.message()};
  auto impl = std::make_unique<Impl>(config, std::move(*sock));
  if (Status st = impl->init_dds(); !st) return Error{st.message()};
  return std::unique_ptr<VirtualRig>(new VirtualRig(std::move(impl)));
}

Result<Summary> VirtualRig::run() { return impl_->run(stop_); }

}  // namespace rdip::virtual_rig
