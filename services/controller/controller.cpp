// The controller's loop (controller.h): the newest State every period, the command toward the
// newest target.
#include "controller.h"

#include <algorithm>
#include <string>

#include "control/rt_loop.h"
#include "cyclone/rt_topics.h"
#include "env/options.h"
#include "policy/observation.h"

namespace rdip::controller {

using namespace std::chrono_literals;

Result<Steering> make_steering(const Config& c) {
  auto lqr = control::LqrController::create(c.params, c.lqr);
  if (!lqr) return Error{lqr.message()};
  std::optional<policy::Policy> policy;
  if (c.mode == "policy") {
    auto p = policy::Policy::load(c.policy);
    if (!p) return Error{p.message()};
    const auto enc = p->info().ep_encoding;
    if (p->obs_size() != policy::observation_size(enc) || p->act_size() != 1)
      return Error{"policy " + c.policy + " has " + std::to_string(p->obs_size()) + " inputs and " +
                   std::to_string(p->act_size()) + " outputs; expected " +
                   std::to_string(policy::observation_size(enc)) + " and 1"};
    policy.emplace(std::move(*p));
  }
  std::optional<mpc::PlannedController> planner;
  if (c.plan) {
    env::EnvOptions e;
    e.params = c.params;
    e.latency_steps = env::latency_steps_for(c.plan_latency_ms, e.dt);
    const control::LqrController* catcher = c.catching.fallback ? &*lqr : nullptr;
    auto pc = mpc::PlannedController::create(*policy, e, c.planning, catcher, c.catching);
    if (!pc) return Error{pc.message()};
    planner.emplace(std::move(*pc));
  }
  return Steering{std::move(*lqr), std::move(policy), std::move(planner)};
}

struct Controller::Impl {
  Impl(const Config& c, Steering s)
      : c_(c), ctl_(std::move(s.lqr), std::move(s.policy), c.catching), planner_(std::move(s.planner)) {
    if (planner_) u_max_ = planner_->u_max();  // the policy's action scale
  }

  Status init() {
    auto p = cyclone::Participant::create(c_.domain, c_.security);
    if (!p) return p.status();
    dp_.emplace(std::move(*p));
    const cyclone::RtTopicNames n{c_.topic_prefix};
    auto ts = cyclone::Topic::create(*dp_, &rdip_rt_State_desc, n.state());
    auto tc = cyclone::Topic::create(*dp_, &rdip_rt_Command_desc, n.command());
    auto tt = cyclone::Topic::create(*dp_, &rdip_rt_Target_desc, n.target());
    if (!ts) return ts.status();
    if (!tc) return tc.status();
    if (!tt) return tt.status();
    ts_.emplace(std::move(*ts));
    tc_.emplace(std::move(*tc));
    tt_.emplace(std::move(*tt));
    auto rs = cyclone::Reader<rdip_rt_State>::create(*dp_, *ts_, cyclone::qos::state(50ms));
    auto wc = cyclone::Writer<rdip_rt_Command>::create(*dp_, *tc_, cyclone::qos::command(std::chrono::nanoseconds(static_cast<long long>(c_.command_deadline_ms * 1e6))));
    auto rt = cyclone::Reader<rdip_rt_Target>::create(*dp_, *tt_, cyclone::qos::latched());
    if (!rs) return rs.status();
    if (!wc) return wc.status();
    if (!rt) return rt.status();
    state_.emplace(std::move(*rs));
    command_.emplace(std::move(*wc));
    target_.emplace(std::move(*rt));
    auto ws = cyclone::WaitSet::create(*dp_);
    if (!ws) return ws.status();
    ws_.emplace(std::move(*ws));
    return ws_->attach_reader(state_->handle());
  }

  Summary run(const std::atomic<bool>& stop) {
    const auto period_ns = static_cast<std::int64_t>(c_.period_ms * 1e6);
    const std::int64_t end = c_.duration > 0 ? control::monotonic_ns() + static_cast<std::int64_t>(c_.duration * 1e9) : 0;
    int ep = c_.initial_target;
    rdip_rt_State st{};
    rdip_rt_Target tg{};
    rdip_rt_Command cmd{};
    cyclone::set_string(cmd.rig, c_.rig_name);
    std::int64_t last = 0;
    std::uint64_t commands = 0;
    while (!stop.load(std::memory_order_relaxed)) {
      if (end && control::monotonic_ns() > end) break;
      ws_->wait(100ms);
      if (target_->take_latest(tg) > 0 && c_.rig_name == tg.rig && tg.ep >= 0 && tg.ep <= 3) ep = tg.ep;
      if (state_->take_latest(st) == 0 || c_.rig_name != st.rig) continue;
      // Every period_ms of the State stream (within half a bridge period).
      if (last != 0 && st.stamp_ns - last < period_ns - 500'000) continue;
      last = st.stamp_ns;
      if (ep < 0) continue;  // no target yet: no command (the bridge holds the arm at rest)
      const model::State x{st.theta, st.alpha, st.beta, st.dtheta, st.dalpha, st.dbeta};
      const auto target = static_cast<model::Equilibrium>(ep);
      double u = ctl_.command(x, target);
      if (planner_ && !ctl_.lqr_active()) {
        if (over_budget_) {  // the last plan overran: this period the policy acts alone
          over_budget_ = false;
          ++unplanned_;
        } else {
          const std::int64_t t0 = control::monotonic_ns();
          u = u_max_ * planner_->act(x, target, u / u_max_, false, commands, cmd.u / u_max_);
          const double ms = (control::monotonic_ns() - t0) * 1e-6;
          plan_ms_sum_ += ms, plan_ms_max_ = std::max(plan_ms_max_, ms), ++plans_;
          over_budget_ = ms > c_.plan_budget_ms;
        }
      }
      cmd.seq = ++commands;
      cmd.stamp_ns = control::monotonic_ns();
      cmd.state_stamp_ns = st.stamp_ns;
      cmd.u = u;
      cmd.target_ep = ep;
      cmd.mode = ctl_.lqr_active() ? 0 : 1;
      command_->write(cmd, writes_, slow_write_);  // a refused or slow write is counted, never waited out
    }
    Summary s;
    s.commands = commands;
    s.switches = ctl_.switches();
    s.planned = planner_.has_value();
    s.plans = plans_, s.unplanned = unplanned_;
    s.plan_ms_mean = plans_ ? plan_ms_sum_ / plans_ : 0.0, s.plan_ms_max = plan_ms_max_;
    s.command_write_failed = writes_.failed, s.command_write_slow = writes_.slow;
    s.command_write_max_us = 1e-3 * static_cast<double>(writes_.max_ns);
    return s;
  }

  Config c_;
  control::PolicyController ctl_;
  std::optional<mpc::PlannedController> planner_;
  double u_max_ = 1;  // with a planner: the policy's
  double plan_ms_sum_ = 0, plan_ms_max_ = 0;
  std::uint64_t plans_ = 0, unplanned_ = 0;
  bool over_budget_ = false;
  cyclone::WriteCounters writes_;  // the Command writes
  std::chrono::nanoseconds slow_write_{static_cast<long long>(c_.slow_write_us * 1e3)};
  std::optional<cyclone::Participant> dp_;
  std::optional<cyclone::Topic> ts_, tc_, tt_;
  std::optional<cyclone::Reader<rdip_rt_State>> state_;
  std::optional<cyclone::Writer<rdip_rt_Command>> command_;
  std::optional<cyclone::Reader<rdip_rt_Target>> target_;
  std::optional<cyclone::WaitSet> ws_;
};

Controller::Controller(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Controller::~Controller() = default;

Result<std::unique_ptr<Controller>> Controller::create(const Config& config, Steering steering) {
  if (auto p = config.validate(); !p.empty()) return Error{"config: " + join_problems(p)};
  auto impl = std::make_unique<Impl>(config, std::move(steering));
  if (Status st = impl->init(); !st) return Error{st.message()};
  return std::unique_ptr<Controller>(new Controller(std::move(impl)));
}

Result<Summary> Controller::run() { return impl_->run(stop_); }

}  // namespace rdip::controller
