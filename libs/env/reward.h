// The reward of Eq. (16), a product of factors each in [0, 1] (ERRATA.md: the intended product
// has all seven factors; the printed one repeats R_beta_dot and drops R_beta and R_theta_dot).
#pragma once

#include <cmath>

#include "env/options.h"
#include "model/dynamics.h"

namespace rdip::env {

struct RewardFactors {
  double u, theta, alpha, beta, dtheta, dalpha, dbeta;
};

// Eq. (16)'s components at state x under input u (rad/s^2) toward target ep.
inline RewardFactors reward_factors(const model::State& x, double u, model::Equilibrium ep) {
  const model::Target t = model::target_angles(ep);
  return {std::exp(-0.005 * std::abs(u)),
          0.5 + 0.5 * std::cos(x.theta),
          0.5 + 0.5 * std::cos(x.alpha - t.alpha),
          0.5 + 0.5 * std::cos(x.beta - t.beta),
          std::exp(-0.02 * std::abs(x.dtheta)),
          std::exp(-0.02 * std::abs(x.dalpha)),
          std::exp(-0.02 * std::abs(x.dbeta))};
}

inline double combine(const RewardFactors& f, RewardForm form) {
  if (form == RewardForm::kPrinted) return f.u * f.theta * f.alpha * f.dbeta * f.dalpha * f.dbeta;
  return f.u * f.theta * f.alpha * f.beta * f.dtheta * f.dalpha * f.dbeta;
}

inline double reward(const model::State& x, double u, model::Equilibrium ep, RewardForm form) {
  return combine(reward_factors(x, u, ep), form);
}

}  // namespace rdip::env
