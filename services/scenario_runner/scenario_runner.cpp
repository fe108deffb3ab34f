// The scenario runner's run (scenario_runner.h): the rig placed, the events fired on time, the
// State stream recorded and the checks evaluated.
#include "scenario_runner.h"

#include <cmath>
#include <cstdio>
#include <string>
#include <thread>
#include <tuple>

#include "control/rt_loop.h"
#include "cyclone/rt_topics.h"

namespace rdip::scenario {

using namespace std::chrono_literals;

struct ScenarioRunner::Impl {
  Impl(const Config& c, Scenario s) : c_(c), s_(std::move(s)) {}

  Status init() {
    auto p = cyclone::Participant::create(c_.domain, c_.security);
    if (!p) return p.status();
    dp_.emplace(std::move(*p));
    const cyclone::RtTopicNames n{c_.topic_prefix};
    for (auto [slot, desc, name] : {std::tuple{&ts_, &rdip_rt_State_desc, n.state()},
                                    std::tuple{&tt_, &rdip_rt_Target_desc, n.target()},
                                    std::tuple{&td_, &rdip_rt_Disturbance_desc, n.disturbance()},
                                    std::tuple{&tl_, &rdip_rt_LifecycleRequest_desc, n.lifecycle()},
                                    std::tuple{&te_, &rdip_rt_EStop_desc, n.estop()},
                                    std::tuple{&tr_, &rdip_rt_EStop_desc, n.estop_release()}}) {
      auto t = cyclone::Topic::create(*dp_, desc, name);
      if (!t) return t.status();
      slot->emplace(std::move(*t));
    }
    // Deep history: the runner records every State it can (best effort, 1 kHz).
    auto rs = cyclone::Reader<rdip_rt_State>::create(
        *dp_, *ts_, {cyclone::QosSpec::Reliability::kBestEffort, cyclone::QosSpec::Durability::kVolatile, 256, 50ms});
    if (!rs) return rs.status();
    state_.emplace(std::move(*rs));
    auto wt = cyclone::Writer<rdip_rt_Target>::create(*dp_, *tt_, cyclone::qos::latched());
    auto wd = cyclone::Writer<rdip_rt_Disturbance>::create(*dp_, *td_, cyclone::qos::event());
    auto wl = cyclone::Writer<rdip_rt_LifecycleRequest>::create(*dp_, *tl_, cyclone::qos::event());
    auto we = cyclone::Writer<rdip_rt_EStop>::create(*dp_, *te_, cyclone::qos::latched());
    auto wr = cyclone::Writer<rdip_rt_EStop>::create(*dp_, *tr_, cyclone::qos::event());
    if (!wt) return wt.status();
    if (!wr) return wr.status();
    if (!wd) return wd.status();
    if (!wl) return wl.status();
    if (!we) return we.status();
    target_.emplace(std::move(*wt));
    disturbance_.emplace(std::move(*wd));
    lifecycle_.emplace(std::move(*wl));
    estop_.emplace(std::move(*we));
    release_.emplace(std::move(*wr));
    return Status::Ok();
  }

  // Errors: the run could not be made.
  Result<RunSummary> run(std::atomic<bool>& stop) {
    rdip_rt_State st{};
    if (!wait_for([&] { return state_->take_latest(st) > 0; }, c_.wait, stop)) {
      char why[320];
      std::snprintf(why, sizeof why, "no State on '%s/state' within %.1f s (is the bridge running?)",
                    c_.topic_prefix.c_str(), c_.wait);
      return Error{why};
    }
    // Subscribers of the events must be matched before anything is sent.
    wait_for([&] { return lifecycle_->matched_readers() > 0; }, 2.0, stop);
    wait_for([&] { return !c_.virtual_rig || disturbance_->matched_readers() > 0; }, 2.0, stop);
    wait_for([&] { return release_->matched_readers() > 0; }, 2.0, stop);
    std::optional<int> first_target;
    for (const auto& e : s_.events)
      if (e.target && e.at <= 0.0) first_target = e.target;
    const bool place = s_.initial_state && c_.virtual_rig;
    // A placed rig is placed while the bridge is INACTIVE (the arm's jump to the initial theta is
    // not a speed the governor may see while ACTIVE), then again after ACTIVATE, held while the
    // first target goes out and the controller's Commands start to flow, and placed a last time:
    // no controller drives the arm towards the target from wherever it rested before.
    if (place)
      if (Status p = place_rig(*s_.initial_state, stop); !p) return Error{p.message()};
    if (first_target && !place) send_target(*first_target);
    release_estop();
    if (c_.activate) {
      send_lifecycle(rdip_rt_TRANSITION_ACTIVATE);
      if (!wait_for([&] { state_->take_latest(st); return st.lifecycle == rdip_rt_LIFECYCLE_ACTIVE; }, 3.0, stop)) {
        return Error{"the bridge did not become ACTIVE (lifecycle " + std::to_string(st.lifecycle) + ")"};
      }
    }
    if (place) {
      if (Status p = place_rig(*s_.initial_state, stop); !p) return Error{p.message()};
      if (first_target) {
        // The rig stays held (placed again every 20 ms, inside its hold) until the controller's
        // Commands reach the bridge (its State no longer flagged stale), then is placed a last
        // time: the controller acts from the first moment of that hold, however late its first
        // Command came (a loaded host), and it never drives an arm that is not held yet.
        send_target(*first_target);
        const auto end = std::chrono::steady_clock::now() + 2s;
        for (bool flowing = false; !flowing && std::chrono::steady_clock::now() < end && !stop.load();) {
          for (int k = 0; k < 10 && !flowing; ++k) {
            std::this_thread::sleep_for(2ms);
            while (state_->take_one(st))
              if (c_.rig_name == st.rig) flowing = !(st.flags & rdip_rt_STATE_FLAG_COMMAND_STALE);
          }
          if (!flowing) send_disturbance(rdip_rt_DISTURBANCE_SET_STATE, *s_.initial_state);
        }
        if (Status p = place_rig(*s_.initial_state, stop); !p) return Error{p.message()};
      }
      std::this_thread::sleep_for(std::chrono::duration<double>(c_.settle));
    }
    state_->take_latest(st);  // drop what came before t = 0

    const std::int64_t t0 = control::monotonic_ns();
    std::size_t next_event = 0;
    while (!stop.load()) {
      const double t = 1e-9 * static_cast<double>(control::monotonic_ns() - t0);
      if (t > s_.duration) break;
      for (; next_event < s_.events.size() && s_.events[next_event].at <= t; ++next_event) fire(s_.events[next_event]);
      while (state_->take_one(st)) {
        if (c_.rig_name != st.rig) continue;
        run_.push_back({1e-9 * static_cast<double>(control::monotonic_ns() - t0),
                        {st.theta, st.alpha, st.beta, st.dtheta, st.dalpha, st.dbeta}, st.u,
                        static_cast<int>(st.lifecycle), st.flags});
      }
      std::this_thread::sleep_for(2ms);
    }
    if (c_.activate) send_lifecycle(rdip_rt_TRANSITION_DEACTIVATE);
    return evaluate_checks();
  }

  // Sends a set-state disturbance and waits for a State that shows its angles (within
  // kPlacedTolerance; the rig holds them, still, for its hold_cycles, whatever rates it releases
  // them with) and an arm rate below kStill: the placement's jump has left the bridge's rate
  // window, so an ACTIVATE now sees no speed from it.
  static constexpr double kPlacedTolerance = 0.02;  // rad: a few encoder counts
  static constexpr double kStill = 1.0;             // rad/s, far below any speed limit
  Status place_rig(const model::State& x, std::atomic<bool>& stop) {
    send_disturbance(rdip_rt_DISTURBANCE_SET_STATE, x);
    rdip_rt_State st{};
    const auto placed = [&] {
      bool seen = false;
      while (state_->take_one(st))
        if (c_.rig_name == st.rig)
          seen = std::abs(st.theta - x.theta) < kPlacedTolerance && std::abs(st.alpha - x.alpha) < kPlacedTolerance &&
                 std::abs(st.beta - x.beta) < kPlacedTolerance && std::abs(st.dtheta) < kStill;
      return seen;
    };
    if (wait_for(placed, 2.0, stop)) return Status::Ok();
    char why[400];
    std::snprintf(why, sizeof why,
                  "the rig did not take the scenario's initial state within 2.0 s (last State theta %.3f, alpha %.3f, "
                  "beta %.3f rad, dtheta %.3f rad/s; is a virtual rig reading '%s/disturbance'? a real rig: --real-rig)",
                  st.theta, st.alpha, st.beta, st.dtheta, c_.topic_prefix.c_str());
    return Error{why};
  }

  template <class F>
  bool wait_for(F f, double seconds, std::atomic<bool>& stop) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end && !stop.load()) {
      if (f()) return true;
      std::this_thread::sleep_for(5ms);
    }
    return false;
  }
  void send_target(int ep) {
    rdip_rt_Target t{};
    cyclone::set_string(t.rig, c_.rig_name);
    t.seq = ++seq_;
    t.ep = ep;
    target_->write(t);
  }
  void send_lifecycle(rdip_rt_LifecycleTransition tr) {
    rdip_rt_LifecycleRequest r{};
    cyclone::set_string(r.rig, c_.rig_name);
    r.seq = ++seq_;
    r.transition = tr;
    lifecycle_->write(r);
  }
  // A release goes on the operators' topic; the press topic gets engaged = false too, so that
  // this writer's latched press does not latch a bridge that starts later.
  void release_estop() {
    rdip_rt_EStop e{};
    cyclone::set_string(e.rig, c_.rig_name);
    e.engaged = false;
    release_->write(e);
    estop_->write(e);
  }
  void send_disturbance(rdip_rt_DisturbanceKind kind, const model::State& x) {
    rdip_rt_Disturbance d{};
    cyclone::set_string(d.rig, c_.rig_name);
    d.seq = ++seq_;
    d.kind = kind;
    d.theta = x.theta, d.alpha = x.alpha, d.beta = x.beta;
    d.dtheta = x.dtheta, d.dalpha = x.dalpha, d.dbeta = x.dbeta;
    disturbance_->write(d);
  }
  void fire(const Event& e) {
    if (e.target) send_target(*e.target);
    if (e.impulse_dalpha || e.impulse_dbeta)
      send_disturbance(rdip_rt_DISTURBANCE_IMPULSE, {0, 0, 0, 0, e.impulse_dalpha.value_or(0), e.impulse_dbeta.value_or(0)});
    if (e.estop) {
      rdip_rt_EStop m{};
      cyclone::set_string(m.rig, c_.rig_name);
      m.engaged = *e.estop;
      cyclone::set_string(m.reason, "scenario " + s_.name);
      if (m.engaged)
        estop_->write(m);
      else
        release_estop();
    }
  }

  // The scenario's checks on the recording, then the implicit one: the bridge never left ACTIVE
  // for FAULT (a speed trip or a lost link), nor for ESTOP unless the scenario engages one.
  RunSummary evaluate_checks() {
    RunSummary sum;
    sum.passed = true;
    for (const auto& c : s_.checks) {
      sum.results.push_back(evaluate(c, run_));
      sum.passed = sum.passed && sum.results.back().passed;
    }
    bool estop_planned = false;
    for (const auto& e : s_.events) estop_planned = estop_planned || e.estop.value_or(false);
    std::optional<double> faulted;
    for (const auto& s : run_)
      if (!faulted && (s.lifecycle == rdip_rt_LIFECYCLE_FAULT || (!estop_planned && s.lifecycle == rdip_rt_LIFECYCLE_ESTOP)))
        faulted = s.t;
    CheckResult r{"bridge stays ACTIVE", !faulted.has_value(), "no FAULT or unplanned ESTOP"};
    if (faulted) r.detail = "the bridge left ACTIVE (FAULT or ESTOP) at " + std::to_string(*faulted) + " s";
    if (run_.empty()) r = {"bridge stays ACTIVE", false, "no State recorded"};
    sum.passed = sum.passed && r.passed;
    sum.results.push_back(r);
    sum.run = std::move(run_);
    return sum;
  }

  Config c_;
  Scenario s_;
  std::vector<Sample> run_;
  unsigned long long seq_ = 0;
  std::optional<cyclone::Participant> dp_;
  std::optional<cyclone::Topic> ts_, tt_, td_, tl_, te_, tr_;
  std::optional<cyclone::Reader<rdip_rt_State>> state_;
  std::optional<cyclone::Writer<rdip_rt_Target>> target_;
  std::optional<cyclone::Writer<rdip_rt_Disturbance>> disturbance_;
  std::optional<cyclone::Writer<rdip_rt_LifecycleRequest>> lifecycle_;
  std::optional<cyclone::Writer<rdip_rt_EStop>> estop_, release_;
};

ScenarioRunner::ScenarioRunner(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ScenarioRunner::~ScenarioRunner() = default;

Result<std::unique_ptr<ScenarioRunner>> ScenarioRunner::create(const Config& config, Scenario scenario) {
  if (auto p = config.validate(); !p.empty()) return Error{join_problems(p)};
  auto impl = std::make_unique<Impl>(config, std::move(scenario));
  if (Status st = impl->init(); !st) return Error{st.message()};
  return std::unique_ptr<ScenarioRunner>(new ScenarioRunner(std::move(impl)));
}

Result<RunSummary> ScenarioRunner::run() { return impl_->run(stop_); }

}  // namespace rdip::scenario
