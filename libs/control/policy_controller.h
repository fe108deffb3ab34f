// The deployed controller's decision, one call per control period (10 ms): an exported policy
// (policy/policy.h) on the Eq. (13) observation, or the LQR of lqr.h, or the policy
// with the LQR as a fallback that catches the pendulums near the target. The fallback switches
// with hysteresis: to the LQR inside the catch region, back to the policy only outside twice its
// size. The region is either a box (in_catch_region with catch_angle and catch_rate) or a level
// of the LQR's own Lyapunov function (LqrController::catch_level below catch_level; twice the
// size is four times the level), which follows the LQR's basin: from the 0.35 rad / 4 rad/s box
// about EP3 the LQR holds 14 % of uniform starts, below level 2 all of them (docs/training.md).
// The controller service (services/controller), the evaluator (libs/eval, --lqr-catch) and the
// trainer (--lqr-catch) run this same code, so what the evaluator measures is what the rig runs.
// Not thread-safe (the policy's workspace); no allocation in command().
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "control/lqr.h"
#include "env/options.h"
#include "model/dynamics.h"
#include "policy/policy.h"

namespace rdip::control {

// The catch region's shape.
enum class CatchRule {
  kBox,    // both pendulum angle errors below catch_angle, both pendulum rates below catch_rate
  kLevel,  // the LQR's Lyapunov level e'Pe / c* below catch_level (LqrController::catch_level)
};

struct PolicyControllerOptions {
  bool fallback = true;       // with a policy: the LQR inside the catch region
  double catch_angle = 0.35;  // [rad]   (kBox)
  double catch_rate = 4.0;    // [rad/s] (kBox)
  CatchRule rule = CatchRule::kLevel;  // the box was the default before session 4
  double catch_level = 2.0;   // (kLevel)
  // The model the catching LQR is designed on (catch_lqr): what the controller is told of the
  // plant, its --params (a rig's identified parameters); Table 2 by default. The plant itself
  // may differ (EnvOptions::params, param_spread): the controller does not know its error.
  model::Params lqr_model;

  // Every problem, naming the field; empty when valid.
  std::vector<std::string> validate() const;
};

// The LQR the deployed controller catches with, for an environment `e`: designed on c.lqr_model
// (Table 2 unless the controller is told otherwise; not on e.params: the controller does not
// know the plant's error) at the agent period, clamped to its action scale. The evaluator
// (--lqr-catch), the trainer (--lqr-catch) and the teacher build theirs so.
Result<LqrController> catch_lqr(const env::EnvOptions& e, const PolicyControllerOptions& c, LqrOptions o = {});

// The fallback's switching rule alone, one per controlled instance (the evaluator keeps one per
// trial): true while the LQR should act.
class CatchSwitch {
 public:
  explicit CatchSwitch(const PolicyControllerOptions& o = {}) : o_(o) {}
  // `lqr` is the controller that would catch (its Lyapunov function, for kLevel).
  bool update(const model::State& x, model::Equilibrium target, const LqrController& lqr);
  void reset() { lqr_active_ = false; }
  // For a checkpoint that resumes mid-episode (the hysteresis keeps the LQR on up to four times
  // the level it switched on below).
  void set_lqr_active(bool on) { lqr_active_ = on; }
  bool lqr_active() const { return lqr_active_; }
  std::uint64_t switches() const { return switches_; }

 private:
  PolicyControllerOptions o_;
  bool lqr_active_ = false;
  std::uint64_t switches_ = 0;
};

// A policy's normalised action `a` (u / u_max) as the deployed controller applies it: the LQR's
// (over u_max) while the switch is on, updated here once per control period with state x.
inline float apply_catch(CatchSwitch& sw, const LqrController& lqr, const model::State& x, model::Equilibrium target,
                         double u_max, float a) {
  return sw.update(x, target, lqr) ? static_cast<float>(lqr.control(x, target) / u_max) : a;
}

class PolicyController {
 public:
  // Without a policy it is the LQR alone.
  PolicyController(LqrController lqr, std::optional<policy::Policy> policy, const PolicyControllerOptions& o);

  // The arm acceleration u [rad/s^2] for state x toward target.
  double command(const model::State& x, model::Equilibrium target);
  // Forget the mode (a new episode or trial): start with the policy again.
  void reset();

  bool lqr_active() const { return !policy_ || catch_.lqr_active(); }
  std::uint64_t switches() const { return catch_.switches(); }
  bool has_policy() const { return policy_.has_value(); }

 private:
  LqrController lqr_;
  std::optional<policy::Policy> policy_;
  PolicyControllerOptions o_;
  CatchSwitch catch_;
  float obs_[16] = {};
};

}  // namespace rdip::control
