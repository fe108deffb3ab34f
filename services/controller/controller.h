// services/controller: steers the rig toward the target EP received on "<prefix>/target". Runs
// every 10 ms of the bridge's State stream (100 Hz, the input held in between by the bridge, as in
// training), in one of two modes:
//   lqr     the LQR stabiliser about the target (libs/control/lqr.h), the baseline;
//   policy  an exported policy (docs/policy_format.md) on the Eq. 13 observation built by
//           libs/policy/observation.h, with the LQR as fallback inside its catch region
//           (libs/control/policy_controller.h, the decision the evaluator also runs);
//           with --plan, each of its actions outside the catch refined by a fresh MPPI plan from
//           the measured state with the policy as the prior (libs/mpc/planned_controller.h, as
//           rdip evaluate --plan), the command then late by the planning time.
// The service skeleton of every service: docs/services.md.
// Errors: make_steering() when what the config names cannot be made (bad input); create() when a
// DDS entity cannot be made; run() does not fail once created.
// Thread-safety: run() on one thread; stop() from any thread or a signal handler (an atomic flag,
// seen within 100 ms).
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "control/lqr.h"
#include "control/policy_controller.h"
#include "core/result.h"
#include "model/params.h"
#include "mpc/planned_controller.h"
#include "policy/policy.h"
#include "security/files.h"

namespace rdip::controller {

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
  double slow_write_us = 200;  // a Command write taking longer is counted slow (Summary)
  std::optional<security::SecurityFiles> security;  // DDS-Security (docs/security.md); none: without
  model::Params params;      // the rig's model: the LQR design and the plans (--params, --set)

  std::vector<std::string> validate() const {
    auto p = lqr.validate();
    if (plan && mode != "policy") p.push_back("--plan needs policy mode");
    if (plan)
      for (auto& q : planning.validate()) p.push_back("plan: " + q);
    if (!(plan_latency_ms >= 0 && plan_latency_ms < period_ms)) p.push_back("plan latency must be in [0, period) ms");
    if (!(plan_budget_ms > 0)) p.push_back("plan budget must be > 0 ms");
    if (!(slow_write_us >= 0 && slow_write_us <= 1e6)) p.push_back("slow_write must be in [0, 1e6] us");
    if (mode != "lqr" && mode != "policy") p.push_back("mode must be 'lqr' or 'policy'");
    if (mode == "policy" && policy.empty()) p.push_back("policy mode needs --policy FILE");
    if (mode == "lqr" && !policy.empty()) p.push_back("--policy takes effect only with --mode policy");
    if (domain < 0 || domain > 232) p.push_back("domain must be 0..232");
    if (!(period_ms >= 1 && period_ms <= 100)) p.push_back("period must be in [1, 100] ms");
    if (!(command_deadline_ms >= period_ms)) p.push_back("command_deadline must be >= period");
    if (initial_target < -1 || initial_target > 3) p.push_back("target must be -1..3");
    if (!(duration >= 0)) p.push_back("duration must be >= 0");
    for (auto& q : catching.validate()) p.push_back(q);
    for (auto& q : model::validate(params)) p.push_back(q);
    return p;
  }
};

// What the controller steers with, made from a valid Config: the LQR designed on its params, the
// policy (policy mode) and the planner (--plan). Errors: an LQR that cannot be designed, a policy
// that cannot be read or does not fit the observation, a planner that cannot be made.
struct Steering {
  control::LqrController lqr;
  std::optional<policy::Policy> policy;
  std::optional<mpc::PlannedController> planner;
};
Result<Steering> make_steering(const Config& c);

struct Summary {
  std::uint64_t commands = 0, switches = 0;  // switches between the policy and the LQR
  bool planned = false;                      // --plan: the rest is about the plans
  std::uint64_t plans = 0, unplanned = 0;    // unplanned: periods after a plan over the budget
  double plan_ms_mean = 0, plan_ms_max = 0;
  // Command writes Cyclone refused (never waited out: max_blocking_time 0), writes slower than
  // Config::slow_write_us, and the longest [us].
  std::uint64_t command_write_failed = 0, command_write_slow = 0;
  double command_write_max_us = 0;
};

class Controller {
 public:
  static Result<std::unique_ptr<Controller>> create(const Config& config, Steering steering);
  ~Controller();
  // Until stop() or Config::duration.
  Result<Summary> run();
  void stop() { stop_.store(true); }

  struct Impl;

 private:
  explicit Controller(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
  std::atomic<bool> stop_{false};
};

}  // namespace rdip::controller
