// The deployed controller's catch over a batch of training environments: wherever an
// instance's catch switch is on (PolicyController's rule), the LQR acts instead of the policy,
// for the targets chosen. `rdip train --lqr-catch` runs it in its one process and the training
// plane's workers in theirs (sim_worker --lqr-catch), so both train the same deployed
// controller: the learner stores the policy's own action, which the environment then ignored,
// and to the critic the catch is part of the environment. Not thread-safe.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "control/policy_controller.h"
#include "env/batch_env.h"

namespace rdip::control {

class BatchCatch {
 public:
  // The LQR of catch_lqr(e, o) and one switch per instance of a batch of `n`; `targets` are the
  // EPs (0..3) it catches toward (toward the others the policy acts alone). Errors: the LQR's.
  static Result<BatchCatch> create(const env::EnvOptions& e, int n, const PolicyControllerOptions& o,
                                   const std::vector<int>& targets);

  // applied = actions (n x 1), with the LQR's action (over u_max) where an instance's switch is
  // on; each switch updates once, on what the instance measures.
  void apply(const env::BatchEnv& env, const float* actions, float* applied);
  // Instance i starts a new episode: its switch goes off.
  void episode_ended(int i) { switches_[static_cast<std::size_t>(i)].reset(); }
  // The switches' states (1: the LQR acts), for a checkpoint; restore takes them back.
  std::vector<std::uint8_t> states() const;
  // Errors: another number of instances (the switches are unchanged then).
  Status restore(const std::vector<std::uint8_t>& on);

 private:
  BatchCatch(LqrController lqr, std::vector<CatchSwitch> switches, std::array<bool, 4> catch_for, double u_max)
      : lqr_(std::move(lqr)), switches_(std::move(switches)), catch_for_(catch_for), u_max_(u_max) {}
  LqrController lqr_;
  std::vector<CatchSwitch> switches_;
  std::array<bool, 4> catch_for_{};
  double u_max_ = 50.0;
};

}  // namespace rdip::control
