// controller: steers the rig toward the target EP received on "<prefix>/target". Runs every
// 10 ms of the bridge's State stream (100 Hz, the input held in between by the bridge, as in
// training), in one of two modes:
//   lqr     the LQR stabiliser about the target (libs/control/lqr.h), the baseline;
//   policy  an exported TQC policy (docs/policy_format.md) on the Eq. 13 observation built by
//           libs/policy/observation.h, with the LQR as fallback inside its catch region
//           (libs/control/policy_controller.h, the decision the evaluator also runs);
//           with --plan, each of its actions outside the catch refined by a fresh MPPI plan from
//           the measured state with the policy as the prior (libs/mpc/planned_controller.h, as
//           rdip evaluate --plan), the command then late by the planning time.
// Exit codes: 0 stopped by a signal or --duration, 2 bad configuration, 1 failure.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <optional>
#include <string>

#include "core/command_line.h"
#include "core/format.h"
#include "control/lqr.h"
#include "control/policy_controller.h"
#include "control/rt_loop.h"
#include "mpc/planned_controller.h"
#include "cyclone/rt_topics.h"
#include "policy/observation.h"
#include "policy/policy.h"
#include "shared/catch_options.h"
#include "shared/security_options.h"

namespace rdip::controller {
namespace {

using namespace std::chrono_literals;

struct Config {
  std::string mode = "lqr";  // lqr | policy
  std::string policy;        // .rdpol path (policy mode)
  control::PolicyControllerOptions catching;  // policy mode: the LQR inside the catch region
  int domain = 60;
  std::string topic_prefix = "rdip/rt";
  std::string rig_name = "rig0";
  double period_ms = 10.0;   // control period on the State stream's clock
  double command_deadline_ms = 20.0;  // offered DEADLINE of Command (<= the bridge's requested)
  int initial_target = -1;   // -1: wait for a Target
  double duration = 0.0;     // seconds; 0: until a signal
  control::LqrOptions lqr;
  bool plan = false;         // policy mode: plan at run time
  mpc::MppiOptions planning = mpc::default_planning();
  double plan_latency_ms = 0;  // the delay the plans assume before their first input acts
  double plan_budget_ms = 8;   // a plan that took longer: the next period acts unplanned
  std::optional<security::SecurityFiles> security;  // DDS-Security (docs/security.md); none: without

  std::vector<std::string> validate() const {
    auto p = lqr.validate();
    if (plan && mode != "policy") p.push_back("--plan needs policy mode");
    if (plan)
      for (auto& q : planning.validate()) p.push_back("plan: " + q);
    if (!(plan_latency_ms >= 0 && plan_latency_ms < period_ms)) p.push_back("plan latency must be in [0, period) ms");
    if (!(plan_budget_ms > 0)) p.push_back("plan budget must be > 0 ms");
    if (mode != "lqr" && mode != "policy") p.push_back("mode must be 'lqr' or 'policy'");
    if (mode == "policy" && policy.empty()) p.push_back("policy mode needs --policy FILE");
    if (mode == "lqr" && !policy.empty()) p.push_back("--policy takes effect only with --mode policy");
    if (domain < 0 || domain > 232) p.push_back("domain must be 0..232");
    if (!(period_ms >= 1 && period_ms <= 100)) p.push_back("period must be in [1, 100] ms");
    if (!(command_deadline_ms >= period_ms)) p.push_back("command_deadline must be >= period");
    if (initial_target < -1 || initial_target > 3) p.push_back("target must be -1..3");
    if (!(duration >= 0)) p.push_back("duration must be >= 0");
    for (auto& q : catching.validate()) p.push_back(q);
    return p;
  }
};

class ControllerService {
 public:
  ControllerService(const Config& c, control::LqrController lqr, std::optional<policy::Policy> policy,
                    std::optional<mpc::PlannedController> planner)
      : c_(c), ctl_(std::move(lqr), std::move(policy), c.catching), planner_(std::move(planner)) {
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

  int run(std::atomic<bool>& stop) {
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
      command_->write(cmd);
    }
    std::fprintf(stderr, "controller: %llu commands, %llu mode switches\n",
                 static_cast<unsigned long long>(commands), static_cast<unsigned long long>(ctl_.switches()));
    if (planner_)
      std::fprintf(stderr,
                   "controller: %llu planned commands, planning %.2f ms mean, %.2f ms max; %llu unplanned after a "
                   "plan over the %.1f ms budget\n",
                   static_cast<unsigned long long>(plans_), plans_ ? plan_ms_sum_ / plans_ : 0.0, plan_ms_max_,
                   static_cast<unsigned long long>(unplanned_), c_.plan_budget_ms);
    return 0;
  }

 private:
  Config c_;
  control::PolicyController ctl_;
  std::optional<mpc::PlannedController> planner_;
  double u_max_ = 1;  // with a planner: the policy's
  double plan_ms_sum_ = 0, plan_ms_max_ = 0;
  std::uint64_t plans_ = 0, unplanned_ = 0;
  bool over_budget_ = false;
  std::optional<cyclone::Participant> dp_;
  std::optional<cyclone::Topic> ts_, tc_, tt_;
  std::optional<cyclone::Reader<rdip_rt_State>> state_;
  std::optional<cyclone::Writer<rdip_rt_Command>> command_;
  std::optional<cyclone::Reader<rdip_rt_Target>> target_;
  std::optional<cyclone::WaitSet> ws_;
};

int bad_config(const std::string& what) {
  std::fprintf(stderr, "controller: %s\n", what.c_str());
  return 2;
}

}  // namespace
}  // namespace rdip::controller

int main(int argc, char** argv) {
  using namespace rdip;
  using namespace rdip::controller;
  Config c;
  std::vector<std::string> sets;
  std::vector<double> q;
  // Each option's own bounds are checked as it is parsed (the error names the flag); those of one
  // option against another after the parse; Config::validate() stays behind them.
  CLI::App app{"RDIP controller: exported policy or LQR at 100 Hz", "controller"};
  app.add_option("--mode", c.mode, "lqr | policy")->check(CLI::IsMember({"lqr", "policy"}));
  app.add_option("--policy", c.policy, "exported policy (.rdpol)");
  app.add_flag("!--no-fallback", c.catching.fallback, "policy mode: never switch to the LQR");
  cli::add_catch_options(app, c.catching, "policy mode: ");
  app.add_option("--domain", c.domain, "DDS domain")->check(in_range(0, 232));
  app.add_option("--topic-prefix", c.topic_prefix, "DDS topic prefix");
  app.add_option("--rig", c.rig_name, "rig name (DDS key)");
  app.add_option("--period-ms", c.period_ms, "control period [ms]")->check(in_range(1, 100));
  app.add_option("--command-deadline-ms", c.command_deadline_ms, "offered DEADLINE of Command [ms]")
      ->check(above(0));
  app.add_option("--target", c.initial_target, "target EP until one arrives (-1: none)")->check(in_range(-1, 3));
  app.add_option("--duration", c.duration, "stop after this many seconds (0: until a signal)")
      ->check(finite_at_least(0));
  app.add_option("--lqr-q", q, "six state weights")->expected(6)->check(finite_at_least(0));  // each
  app.add_option("--lqr-r", c.lqr.r, "input weight")->check(above(0));
  std::string params_file;
  app.add_option("--params", params_file,
                 "the rig's model for the LQR design and the plans (YAML, libs/model format, e.g. rdip identify's; "
                 "default Table 2); a policy from rdip make-policy --params FILE is run with the same FILE");
  app.add_option("--set", sets, "NAME=VALUE: model parameter for the LQR design (and the plans' model)");
  app.add_flag("--plan", c.plan, "policy mode: refine each action by a fresh MPPI plan from the measured state");
  app.add_option("--plan-samples", c.planning.samples, "--plan: sampled input sequences per step")
      ->check(in_range(2, mpc::MppiOptions::kMaxSamples));
  app.add_option("--plan-horizon", c.planning.horizon, "--plan: agent steps planned ahead")
      ->check(in_range(1, mpc::MppiOptions::kMaxHorizon));
  app.add_option("--plan-sigma", c.planning.sigma, "--plan: noise std on the action (action units)")
      ->check(above(0));
  app.add_option("--plan-latency-ms", c.plan_latency_ms, "--plan: the delay the plans assume before their first input acts [ms]")
      ->check(finite_at_least(0));
  app.add_option("--plan-budget-ms", c.plan_budget_ms, "--plan: after a plan that took longer, one period acts unplanned [ms]")
      ->check(above(0));
  cli::SecurityOptions security;
  security.add_to(app, "controller");
  if (auto exit_status = rdip::parse_command_line(app, argc, argv, "controller")) return *exit_status;
  if (auto p = security.problem(false); !p.empty()) return bad_config(p);
  if (auto st = security.check(); !st) return bad_config(st.message());
  c.security = security.files();
  for (const char* name : {"--plan-samples", "--plan-horizon", "--plan-sigma", "--plan-latency-ms", "--plan-budget-ms"})
    if (!c.plan && app.get_option(name)->count() > 0) return bad_config(std::string(name) + " takes effect only with --plan");
  if (c.mode != "policy" && app.get_option("--no-fallback")->count() > 0)
    return bad_config("--no-fallback takes effect only with --mode policy");
  if (!(c.command_deadline_ms >= c.period_ms))
    return bad_config("--command-deadline-ms (" + format_number(c.command_deadline_ms) + ") must be >= --period-ms (" +
                      format_number(c.period_ms) + ")");
  // A plan's assumed latency lies within one control period.
  if (!(c.plan_latency_ms < c.period_ms))
    return bad_config("--plan-latency-ms (" + format_number(c.plan_latency_ms) + ") must be < --period-ms (" +
                      format_number(c.period_ms) + ")");
  if (!q.empty())
    for (int i = 0; i < 6; ++i) c.lqr.q[i] = q[i];
  c.lqr.dt = c.period_ms * 1e-3;
  if (auto p = c.validate(); !p.empty()) return bad_config(join_problems(p));
  auto set = model::params_from_options(params_file, sets);
  if (!set) return bad_config(set.message());
  const model::Params params = *set;
  if (auto p = model::validate(params); !p.empty()) return bad_config(join_problems(p));
  auto lqr = control::LqrController::create(params, c.lqr);
  if (!lqr) return bad_config(lqr.message());
  std::optional<policy::Policy> policy;
  if (c.mode == "policy") {
    auto p = policy::Policy::load(c.policy);
    if (!p) return bad_config(p.message());
    const auto enc = p->info().ep_encoding;
    if (p->obs_size() != policy::observation_size(enc) || p->act_size() != 1)
      return bad_config("policy " + c.policy + " has " + std::to_string(p->obs_size()) + " inputs and " +
                        std::to_string(p->act_size()) + " outputs; expected " +
                        std::to_string(policy::observation_size(enc)) + " and 1");
    policy.emplace(std::move(*p));
  }
  std::optional<mpc::PlannedController> planner;
  if (c.plan) {
    env::EnvOptions e;
    e.params = params;
    e.latency_steps = env::latency_steps_for(c.plan_latency_ms, e.dt);
    const control::LqrController* catcher = c.catching.fallback ? &*lqr : nullptr;
    auto pc = mpc::PlannedController::create(*policy, e, c.planning, catcher, c.catching);
    if (!pc) return bad_config(pc.message());
    planner.emplace(std::move(*pc));
  }
  std::atomic<bool> stop{false};
  control::install_stop_signals(&stop);
  ControllerService service(c, std::move(*lqr), std::move(policy), std::move(planner));
  if (auto st = service.init(); !st) {
    std::fprintf(stderr, "controller: %s\n", st.message().c_str());
    return 1;
  }
  return service.run(stop);
}
