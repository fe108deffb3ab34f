// The deployed controller refined by planning at run time: at every agent step the MPPI planner
// (mpc/mppi.h) plans afresh over its horizon with the deployed controller itself (the policy, and
// the LQR catch when given) as its prior, and the first input of the plan is applied. Where the
// catch is on, the LQR acts as it is (no plan). Unlike rdip-lab demos' teacher (mpc/teacher.h), this
// is a controller: it plans from the state it *measures* (on the deployed path, what the encoders
// and the rate estimator report), on the nominal model (no parameter spread: it does not know
// the plant's error), with the controller's own latency, and each plan is a function of the
// measured state and its seed alone (a fresh plan, the noise from `seed`), so a batch of
// instances may be planned in any order or on any thread.
//
// Its cost is the planner's: samples x horizon agent steps of the model and of the policy per
// control step (docs/benchmarks.md: whether that fits the 10 ms agent period).
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "control/lqr.h"
#include "control/policy_controller.h"
#include "core/result.h"
#include "env/options.h"
#include "mpc/mppi.h"
#include "policy/policy.h"

namespace rdip::mpc {

// The planner's options at run time unless given (rdip evaluate --plan, controller --plan): 64
// samples over 100 agent steps (1 s), sigma 0.3, temperature 0.1, knots every 5 steps.
inline MppiOptions default_planning() {
  MppiOptions m;
  m.samples = 64, m.horizon = 100, m.sigma = 0.3;
  return m;
}

// The deployed controller as a planner's prior: the policy on each rollout's observation and,
// with `lqr`, the catch on what the rollout measures, one switch per rollout (`switches`, one
// per sample, reset on a rollout's first step); where the catch acts the action is locked (no
// residual). `policy`, `lqr` and `switches` must outlive the prior.
Prior deployed_prior(policy::Policy& policy, const control::LqrController* lqr,
                     std::vector<control::CatchSwitch>& switches, double u_max);

class PlannedController {
 public:
  // `env`: the controller's world (physics, limits, reward, encoding, latency; its encoders and
  // parameter spread are the plant's and are not planned with). `lqr` (may be null: the policy
  // alone) is copied. Errors: invalid MPPI or environment options, a policy that does not fit
  // the environment's encoding.
  static Result<PlannedController> create(const policy::Policy& policy, const env::EnvOptions& env,
                                          const MppiOptions& mppi, const control::LqrController* lqr,
                                          const control::PolicyControllerOptions& catch_options = {});
  PlannedController(PlannedController&&) noexcept;
  PlannedController& operator=(PlannedController&&) noexcept;
  ~PlannedController();

  // The action to apply now (action units, [-1, 1]) at the measured state x toward `target`,
  // given the deployed controller's own action there (`base`) and whether its catch has the
  // pendulums (`locked`: then `base` itself); the plan's noise is drawn from `seed`. `held`: the
  // action applied last, which the plant holds over the controller's latency (the plans model it).
  double act(const model::State& x, model::Equilibrium target, double base, bool locked, std::uint64_t seed,
             double held = 0.0);
  // The policy's action scale [rad/s^2]: u = u_max * action.
  double u_max() const;

 private:
  struct Impl;
  explicit PlannedController(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace rdip::mpc
