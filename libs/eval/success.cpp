#include "eval/success.h"

#include <cmath>

namespace rdip::eval {

bool within(const model::State& x, model::Equilibrium target, const Tolerance& tol) {
  const model::Target t = model::target_angles(target);
  return std::abs(model::wrap_angle(x.alpha - t.alpha)) <= tol.angle &&
         std::abs(model::wrap_angle(x.beta - t.beta)) <= tol.angle &&
         std::abs(x.dalpha) <= tol.rate && std::abs(x.dbeta) <= tol.rate &&
         std::abs(x.dtheta) <= tol.arm_speed;
}

bool settled(const std::vector<model::State>& trajectory, double dt, model::Equilibrium target,
             const Tolerance& tol, double hold_s) {
  const auto hold = static_cast<std::size_t>(std::llround(hold_s / dt));
  if (hold == 0 || trajectory.size() < hold) return false;
  for (std::size_t k = trajectory.size() - hold; k < trajectory.size(); ++k)
    if (!within(trajectory[k], target, tol)) return false;
  return true;
}

}  // namespace rdip::eval
