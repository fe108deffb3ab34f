// The hardware bridge's loop (hardware_bridge.h): telemetry in, State out, the newest Command
// through the safety governor to the rig.
#include "hardware_bridge.h"

#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include "core/format.h"
#include "control/rt_loop.h"
#include "cyclone/rt_topics.h"
#include "env/options.h"
#include "estimation/compensated_difference.h"
#include "estimation/observer.h"
#include "rig_protocol/encoders.h"
#include "rig_protocol/link.h"
#include "rig_protocol/packet.h"
#include "rig_protocol/udp.h"
#include "safety.h"

namespace rdip::bridge {
namespace {

using namespace std::chrono_literals;

template <class T>
struct Endpoint {
  std::optional<cyclone::Topic> topic;
  std::optional<T> ep;
  T* operator->() { return &*ep; }
};

}  // namespace

struct HardwareBridge::Impl {
  explicit Impl(const Config& c)
      : c_(c), gov_(c.safety, c.period_ms * 1e-3), rt_(c.rate_window), ra_(c.rate_window),
        rb_(c.rate_window), rates_(*env::parse_rate_estimate(c.rate_estimator)),
        observer_(model::coefficients(c.params), c.observer_config()),
        compensated_(model::coefficients(c.params), c.rate_window) {}

  Status init() {
    auto s = rig::UdpSocket::bind(c_.bind, c_.port);
    if (!s) return s.status();
    sock_.emplace(std::move(*s));
    auto peer = rig::make_endpoint(c_.rig_ip, c_.rig_port);
    if (!peer) return peer.status();
    rig_ = *peer;
    if (c_.key) key_.emplace(*c_.key);
    link_.emplace(key_ ? &*key_ : nullptr, rig_);
    auto p = cyclone::Participant::create(c_.domain, c_.security);
    if (!p) return p.status();
    dp_.emplace(std::move(*p));
    const cyclone::RtTopicNames n{c_.topic_prefix};
    const auto ns = [](double ms) { return std::chrono::nanoseconds(static_cast<long long>(ms * 1e6)); };
    if (auto st = make_writer(state_, &rdip_rt_State_desc, n.state(), cyclone::qos::state(ns(c_.state_deadline_ms))); !st) return st;
    if (auto st = make_writer(stats_, &rdip_rt_BridgeStats_desc, n.stats(), cyclone::qos::stats()); !st) return st;
    if (auto st = make_reader(command_, &rdip_rt_Command_desc, n.command(), cyclone::qos::command(ns(c_.command_deadline_ms))); !st) return st;
    if (auto st = make_reader(estop_, &rdip_rt_EStop_desc, n.estop(), cyclone::qos::latched()); !st) return st;
    if (auto st = make_reader(release_, &rdip_rt_EStop_desc, n.estop_release(), cyclone::qos::event()); !st) return st;
    if (auto st = make_reader(lifecycle_, &rdip_rt_LifecycleRequest_desc, n.lifecycle(), cyclone::qos::event()); !st) return st;
    return Status::Ok();
  }

  Summary run(const std::atomic<bool>& stop) {
    if (c_.realtime) {
      if (auto st = control::enable_realtime(c_.priority); !st)
        std::fprintf(stderr, "hardware_bridge: warning: %s; running without real-time scheduling\n",
                     st.message().c_str());
      else
        realtime_ = true;
    }
    if (c_.cpu >= 0)
      if (auto st = control::pin_to_cpu(c_.cpu); !st)
        std::fprintf(stderr, "hardware_bridge: warning: %s; running unpinned\n", st.message().c_str());
    const auto period_ns = static_cast<std::int64_t>(c_.period_ms * 1e6);
    const double dt = c_.period_ms * 1e-3;
    control::PeriodicTimer timer(period_ns);
    const auto limit = static_cast<std::uint64_t>(c_.duration / dt);
    std::optional<Transition> pending = c_.autostart ? std::optional(Transition::kActivate) : std::nullopt;
    rdip_rt_State st{};
    cyclone::set_string(st.rig, c_.rig_name);
    rdip_rt_Command cmd{};
    rdip_rt_EStop es{};
    rdip_rt_LifecycleRequest lr{};
    std::optional<double> command_u;
    std::int64_t command_at = 0, telemetry_at = control::monotonic_ns(), last_start = 0;
    bool estop = false, rig_fault = false;
    rig::Buffer buf;
    std::uint32_t tx_seq = 0;

    for (std::uint64_t k = 0; !stop.load(std::memory_order_relaxed); ++k) {
      if (limit > 0 && k >= limit) break;
      const std::int64_t start = control::monotonic_ns();
      loops_ = k + 1;
      if (last_start != 0) period_hist_.add(start - last_start);
      last_start = start;

      // 1. Read: drain telemetry, keep the newest valid packet. The rig's clock and ours drift in
      // phase, so a loop now and then finds two packets (and the next none): the older one is
      // published too, with the u the last loop applied (what the rig ran during it), so that
      // the State stream carries every rig sample (a recorder needs them all).
      rig::Endpoint from;
      bool fresh = false;
      for (long n; (n = sock_->recv(buf, from)) >= 0;) {
        rig::TelemetryPacket t;
        const bool accepted = link_->receive(buf, n, from, start, t);
        say_first_refusals(from);
        if (!accepted) continue;  // counted by link_ (docs/rig_protocol.md, "Validation")
        if (fresh) {
          st.seq = ++state_seq_;
          st.stamp_ns = control::monotonic_ns();
          state_->write(st, state_writes_, slow_write_);
        }
        fresh = true;
        telemetry_at = start;
        rig_fault = t.status & (rig::kStatusSpeedTrip | rig::kStatusFault);
        st.rig_stamp_ns = t.stamp_ns;
        st.theta = c_.theta_at_zero + rig::counts_to_angle(t.counts_theta, c_.encoders.counts_theta);
        st.alpha = c_.alpha_at_zero + rig::counts_to_angle(t.counts_alpha, c_.encoders.counts_alpha);
        st.beta = c_.beta_at_zero + rig::counts_to_angle(t.counts_beta, c_.encoders.counts_beta);
        estimate_rates(t.stamp_ns, st);
      }

      // 2. The newest Command, E-stop and lifecycle requests for this rig.
      if (command_->take_latest(cmd) > 0 && c_.rig_name == cmd.rig) {
        command_u = cmd.u;
        command_at = start;
        latency_hist_.add(start - cmd.state_stamp_ns);
        compute_hist_.add(cmd.stamp_ns - cmd.state_stamp_ns);
      }
      // Presses latch (any identity may press: "<prefix>/estop"); only a release on the
      // operators' topic ("<prefix>/estop_release") unlatches. A release on the press topic is
      // ignored, so that the permissions decide who releases. Every pending sample is looked at
      // (a press is never hidden behind a later sample), and a press in the loop of a release wins.
      while (release_->take_one(es))
        if (c_.rig_name == es.rig && !es.engaged) estop = false;
      while (estop_->take_one(es))
        if (c_.rig_name == es.rig && es.engaged) estop = true;
      while (lifecycle_->take_one(lr))
        if (c_.rig_name == lr.rig) pending = static_cast<Transition>(lr.transition);

      // 3. Safety governor.
      SafetyInputs in;
      in.dtheta = guard_dtheta_;  // the backward difference, whatever the published estimate
      in.command = command_u;
      in.command_age = 1e-9 * static_cast<double>(start - command_at);
      in.telemetry_age = 1e-9 * static_cast<double>(start - telemetry_at);
      in.rig_fault = rig_fault;
      in.estop = estop;
      in.request = pending;
      pending.reset();
      const std::uint64_t trips_before = gov_.counters().speed_trips;
      const SafetyOutput out = gov_.step(in);
      if (gov_.counters().speed_trips != trips_before)  // once per trip: say which guard fired
        std::fprintf(stderr,
                     "hardware_bridge: FAULT at loop %llu: measured arm speed %.3f rad/s (limit %.1f), "
                     "rig fault flag %d\n",
                     static_cast<unsigned long long>(k), in.dtheta, c_.safety.max_arm_speed, in.rig_fault ? 1 : 0);

      // 4. Publish State (what the controller sees: the measurement and the u about to apply).
      st.seq = ++state_seq_;
      st.stamp_ns = control::monotonic_ns();
      st.u = out.enable ? out.u : 0.0;
      st.lifecycle = static_cast<rdip_rt_LifecycleState>(out.state);
      st.flags = out.flags;
      state_->write(st, state_writes_, slow_write_);  // a refused or slow write is counted, never waited out

      // 5. Write the command packet; a disabled motor still gets packets (keeps the link alive).
      rig::CommandPacket p;
      p.seq = ++tx_seq;
      p.stamp_ns = st.stamp_ns;
      p.mode = rig::CommandMode::kAcceleration;
      p.flags = out.enable ? rig::kCommandEnableMotor : 0;
      p.value = static_cast<float>(st.u);
      p.ack_seq = 0;
      const std::size_t n = rig::encode(p, buf, key_ ? &*key_ : nullptr);
      sock_->send({buf.data(), n}, rig_);

      if (k % static_cast<std::uint64_t>(c_.stats_every) == 0) publish_stats(timer, k + 1);
      timer.wait();
    }
    publish_stats(timer, 0);
    return summary(timer);
  }

  template <class W>
  Status make_writer(Endpoint<W>& e, const dds_topic_descriptor_t* d, const std::string& name, const cyclone::QosSpec& q) {
    auto t = cyclone::Topic::create(*dp_, d, name);
    if (!t) return t.status();
    e.topic.emplace(std::move(*t));
    auto w = W::create(*dp_, *e.topic, q);
    if (!w) return w.status();
    e.ep.emplace(std::move(*w));
    return Status::Ok();
  }
  template <class R>
  Status make_reader(Endpoint<R>& e, const dds_topic_descriptor_t* d, const std::string& name, const cyclone::QosSpec& q) {
    return make_writer(e, d, name, q);  // same shape
  }

  // st's rates from its new angles (and, for the model-based estimates, the u the rig ran since
  // the last sample: st.u, the last loop's). The first sample, one after a gap of over 0.1 s and
  // one stamped before the last (the rig restarted) restart a model-based estimate at rest at the
  // measured angles. The arm's backward difference is kept whatever the estimate: it is the
  // safety governor's speed (guard_dtheta_), what the encoder measured and not what a model
  // predicts the command did (a model-based estimate believes a ramp to rest at once, while the
  // arm's drive lags it, and the governor's rest decisions would chatter).
  void estimate_rates(std::int64_t stamp_ns, rdip_rt_State& st) {
    const double dt = 1e-9 * static_cast<double>(stamp_ns - last_stamp_);
    const bool restart = last_stamp_ == 0 || dt > 0.1 || dt < 0;
    last_stamp_ = stamp_ns;
    guard_dtheta_ = rt_.add(stamp_ns, st.theta);
    if (rates_ == env::RateEstimate::kDifference) {
      st.dtheta = guard_dtheta_;
      st.dalpha = ra_.add(stamp_ns, st.alpha);
      st.dbeta = rb_.add(stamp_ns, st.beta);
      return;
    }
    const bool observer = rates_ == env::RateEstimate::kObserver;
    model::State x{st.theta, st.alpha, st.beta, 0.0, 0.0, 0.0};
    if (restart && observer)
      observer_.reset(x);
    else if (restart)
      compensated_.reset(x);
    else if (observer)
      x = observer_.update(dt, st.u, st.theta, st.alpha, st.beta);
    else
      x = compensated_.update(dt, st.u, st.theta, st.alpha, st.beta);
    // The observer's angles are filtered; the State keeps the encoders' (what the rig reported).
    st.dtheta = x.dtheta, st.dalpha = x.dalpha, st.dbeta = x.dbeta;
  }

  // The first packet refused for a wrong tag, a foreign sender or a sequence jump is named on
  // stderr, once per kind (a flood is only counted: BridgeStats and the exit JSON).
  void say_first_refusals(const rig::Endpoint& from) {
    const rig::LinkCounters n = link_->counters();
    const auto say = [&](std::uint64_t now, std::uint64_t& before, const char* what, const char* counter) {
      if (now > 0 && before == 0)
        std::fprintf(stderr, "hardware_bridge: refused telemetry from %s: %s (counted in %s; further ones only counted)\n",
                     rig::to_string(from).c_str(), what, counter);
      before = now;
    };
    say(n.bad_tag, said_.bad_tag, "authentication tag missing or wrong", "rx_bad_tag");
    say(n.foreign, said_.foreign, "not the rig's address and port", "rx_foreign");
    say(n.jumps, said_.jumps, "sequence number beyond the window", "rx_seq_jumps");
  }

  void fill_stats(const control::PeriodicTimer& timer, std::uint64_t loops, rdip_rt_BridgeStats& s) {
    cyclone::set_string(s.rig, c_.rig_name);
    s.lifecycle = static_cast<rdip_rt_LifecycleState>(gov_.state());
    (void)loops;
    s.loops = loops_;
    s.overruns = timer.overruns();
    s.state_deadline_missed = state_.ep->deadline_missed();
    s.command_deadline_missed = command_.ep->deadline_missed();
    const auto& n = gov_.counters();
    s.stale_events = n.stale_events;
    s.speed_trips = n.speed_trips;
    s.accel_clamps = n.accel_clamps;
    s.estops = n.estops;
    const rig::LinkCounters rx = link_->counters();
    s.rx_packets = rx.packets;
    s.rx_malformed = rx.malformed;
    s.rx_bad_checksum = rx.bad_checksum;
    s.rx_out_of_order = rx.out_of_order;
    s.rx_lost = rx.lost;
    s.rx_bad_tag = rx.bad_tag;
    s.rx_foreign = rx.foreign;
    s.rx_seq_jumps = rx.jumps;
    s.link_authenticated = link_->authenticated();
    s.period_p50_ns = period_hist_.quantile(0.5);
    s.period_p99_ns = period_hist_.quantile(0.99);
    s.period_p999_ns = period_hist_.quantile(0.999);
    s.period_max_ns = period_hist_.max();
    s.latency_p50_ns = latency_hist_.quantile(0.5);
    s.latency_p99_ns = latency_hist_.quantile(0.99);
    s.latency_max_ns = latency_hist_.max();
    s.realtime = realtime_;
    s.state_write_failed = state_writes_.failed;
    s.state_write_slow = state_writes_.slow;
    s.state_write_max_ns = state_writes_.max_ns;
    s.stats_write_failed = stats_writes_.failed;
    s.stats_write_slow = stats_writes_.slow;
    s.stats_write_max_ns = stats_writes_.max_ns;
  }
  void publish_stats(const control::PeriodicTimer& timer, std::uint64_t loops) {
    rdip_rt_BridgeStats s{};
    fill_stats(timer, loops, s);
    stats_.ep->write(s, stats_writes_, slow_write_);
  }
  Summary summary(const control::PeriodicTimer& timer) {
    Summary s;
    fill_stats(timer, 0, s.stats);
    s.latency_samples = latency_hist_.count();
    s.link_losses = gov_.counters().link_losses;
    s.controller_p50_ns = compute_hist_.quantile(0.5);
    s.controller_p99_ns = compute_hist_.quantile(0.99);
    s.controller_max_ns = compute_hist_.max();
    s.rig_faults = gov_.counters().rig_faults;
    s.last_trip_dtheta = gov_.counters().last_trip_dtheta;
    s.lifecycle = to_string(gov_.state());
    s.observer = observer_.counts();
    return s;
  }

  bool realtime_ = false;  // SCHED_FIFO and mlockall in effect
  Config c_;
  SafetyGovernor gov_;
  rig::RateEstimator rt_, ra_, rb_;
  double guard_dtheta_ = 0;  // the arm's backward difference: the safety governor's speed
  env::RateEstimate rates_;
  estimation::StateObserver observer_;
  estimation::CompensatedDifference compensated_;
  std::int64_t last_stamp_ = 0;  // the rig stamp of the last sample
  std::optional<rig::UdpSocket> sock_;
  rig::Endpoint rig_;
  std::optional<rig::HmacSha256> key_;  // none on an --insecure-link
  std::optional<rig::LinkReceiver> link_;
  rig::LinkCounters said_{};  // the refusals already named on stderr (the first of each kind)
  std::uint64_t loops_ = 0, state_seq_ = 0;
  // latency_hist_: State stamp -> the Command answering it taken by this loop (includes the wait
  // for the next bridge period); compute_hist_: State stamp -> the controller's Command stamp
  // (DDS delivery + the controller's computation).
  control::DurationHistogram period_hist_, latency_hist_, compute_hist_;
  // The loop's writes, timed: a write that fails or takes over slow_write_ is counted (BridgeStats).
  cyclone::WriteCounters state_writes_, stats_writes_;
  std::chrono::nanoseconds slow_write_{static_cast<long long>(c_.slow_write_us * 1e3)};
  std::optional<cyclone::Participant> dp_;
  Endpoint<cyclone::Writer<rdip_rt_State>> state_;
  Endpoint<cyclone::Writer<rdip_rt_BridgeStats>> stats_;
  Endpoint<cyclone::Reader<rdip_rt_Command>> command_;
  Endpoint<cyclone::Reader<rdip_rt_EStop>> estop_, release_;
  Endpoint<cyclone::Reader<rdip_rt_LifecycleRequest>> lifecycle_;
};

HardwareBridge::HardwareBridge(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
HardwareBridge::~HardwareBridge() = default;

Result<std::unique_ptr<HardwareBridge>> HardwareBridge::create(const Config& config) {
  if (auto p = config.validate(); !p.empty()) return Error{"config: " + join_problems(p)};
  auto impl = std::make_unique<Impl>(config);
  if (Status st = impl->init(); !st) return Error{st.message()};
  return std::unique_ptr<HardwareBridge>(new HardwareBridge(std::move(impl)));
}

Result<Summary> HardwareBridge::run() { return impl_->run(stop_); }

Json summary_json(const Summary& sum) {
  const rdip_rt_BridgeStats& s = sum.stats;
  const auto us = [](double ns) { return decimals(1e-3 * ns, 1); };
  Json j;
  j["loops"] = s.loops;
  j["overruns"] = s.overruns;
  j["state_deadline_missed"] = s.state_deadline_missed;
  j["command_deadline_missed"] = s.command_deadline_missed;
  j["stale_events"] = s.stale_events;
  j["speed_trips"] = s.speed_trips;
  j["accel_clamps"] = s.accel_clamps;
  j["estops"] = s.estops;
  j["rx_packets"] = s.rx_packets;
  j["rx_malformed"] = s.rx_malformed;
  j["rx_bad_checksum"] = s.rx_bad_checksum;
  j["rx_out_of_order"] = s.rx_out_of_order;
  j["rx_lost"] = s.rx_lost;
  j["rx_bad_tag"] = s.rx_bad_tag;
  j["rx_foreign"] = s.rx_foreign;
  j["rx_seq_jumps"] = s.rx_seq_jumps;
  j["link_authenticated"] = static_cast<bool>(s.link_authenticated);
  j["period_p50_us"] = us(s.period_p50_ns);
  j["period_p99_us"] = us(s.period_p99_ns);
  j["period_p999_us"] = us(s.period_p999_ns);
  j["period_max_us"] = us(s.period_max_ns);
  j["latency_p50_us"] = us(s.latency_p50_ns);
  j["latency_p99_us"] = us(s.latency_p99_ns);
  j["latency_max_us"] = us(s.latency_max_ns);
  j["latency_samples"] = sum.latency_samples;
  j["link_losses"] = sum.link_losses;
  j["controller_p50_us"] = us(sum.controller_p50_ns);
  j["controller_p99_us"] = us(sum.controller_p99_ns);
  j["controller_max_us"] = us(sum.controller_max_ns);
  j["rig_faults"] = sum.rig_faults;
  j["last_trip_dtheta"] = decimals(sum.last_trip_dtheta, 3);
  j["realtime"] = static_cast<bool>(s.realtime);
  j["lifecycle"] = sum.lifecycle;
  j["state_write_failed"] = s.state_write_failed;
  j["state_write_slow"] = s.state_write_slow;
  j["state_write_max_us"] = us(s.state_write_max_ns);
  j["stats_write_failed"] = s.stats_write_failed;
  j["stats_write_slow"] = s.stats_write_slow;
  j["stats_write_max_us"] = us(s.stats_write_max_ns);
  // The observer at rest and fast (quiet holds, issue 26): its samples, the share of them fast,
  // and the samples that set it fast by an angle's innovation or by the arm's rate.
  j["observer_samples"] = sum.observer.samples;
  j["observer_fast_share"] =
      decimals(sum.observer.samples ? static_cast<double>(sum.observer.fast) / sum.observer.samples : 0.0, 4);
  j["observer_fast_by_angle"] = sum.observer.by_angle;
  j["observer_fast_by_arm"] = sum.observer.by_arm;
  return j;
}

}  // namespace rdip::bridge
