#include "control/policy_controller.h"

#include "model/fast_trig.h"
#include "policy/observation.h"

namespace rdip::control {

std::vector<std::string> PolicyControllerOptions::validate() const {
  std::vector<std::string> p;
  if (!(catch_angle > 0 && catch_angle <= 3.15)) p.push_back("catch_angle must be in (0, pi] rad");
  if (!(catch_rate > 0 && catch_rate < 1e3)) p.push_back("catch_rate must be > 0 rad/s");
  if (!(catch_level > 0 && catch_level < 1e6)) p.push_back("catch_level must be > 0");
  return p;
}

Result<LqrController> catch_lqr(const env::EnvOptions& e, const PolicyControllerOptions& catching, LqrOptions o) {
  o.dt = e.dt * e.substeps;
  o.u_max = e.u_max;
  auto c = LqrController::create(catching.lqr_model, o);
  if (!c) return Error{"LQR of the catch: " + c.message()};
  return c;
}

PolicyController::PolicyController(LqrController lqr, std::optional<policy::Policy> policy,
                                   const PolicyControllerOptions& o)
    : lqr_(std::move(lqr)), policy_(std::move(policy)), o_(o), catch_(o) {}

bool CatchSwitch::update(const model::State& x, model::Equilibrium target, const LqrController& lqr) {
  // Hysteresis: enter the LQR inside the catch region, leave it outside twice its size.
  bool inside = false, outside = false;
  if (o_.rule == CatchRule::kLevel) {
    const double level = lqr.catch_level(x, target);
    inside = level < o_.catch_level, outside = level > 4 * o_.catch_level;
  } else {
    inside = in_catch_region(x, target, o_.catch_angle, o_.catch_rate);
    outside = !in_catch_region(x, target, 2 * o_.catch_angle, 2 * o_.catch_rate);
  }
  if ((!lqr_active_ && inside) || (lqr_active_ && outside)) {
    lqr_active_ = !lqr_active_;
    ++switches_;
  }
  return lqr_active_;
}

void PolicyController::reset() { catch_.reset(); }

double PolicyController::command(const model::State& x, model::Equilibrium target) {
  if (!policy_ || (o_.fallback && catch_.update(x, target, lqr_))) return lqr_.control(x, target);
  const policy::PolicyInfo& info = policy_->info();
  policy::write_observation<model::FastTrig>(x, static_cast<int>(target), info.ep_encoding, info.rate_scale, obs_);
  float a = 0;
  policy_->act(obs_, 1, &a);
  return static_cast<double>(a) * info.u_max;
}

}  // namespace rdip::control
