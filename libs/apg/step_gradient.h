// The per-step pieces of the analytic gradient (libs/apg): one agent step of the exact model and
// its Jacobians, Eq. (16) and its gradient, the limits, and the observation's adjoint.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <unsupported/Eigen/AutoDiff>

#include "env/options.h"
#include "env/reward.h"
#include "model/dynamics.h"
#include "policy/observation.h"

namespace rdip::apg::detail {

// What in the environment's options the analytic gradient cannot follow, in words (empty: none).
inline std::vector<std::string> undifferentiable(const env::EnvOptions& env) {
  std::vector<std::string> p;
  if (env.encoders.on() || env.latency_steps != 0)
    p.push_back("the analytic gradient needs the exact state: encoders and latency off");
  if (env.reward != env::RewardForm::kCorrected) p.push_back("the analytic gradient has the corrected reward only");
  return p;
}

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Deriv = Eigen::Matrix<double, 7, 1>;  // d/d(x1..x6, u)
using AD = Eigen::AutoDiffScalar<Deriv>;

// One agent step x' = F(x, u) (`substeps` RK4 steps of dt, u held) and its Jacobians.
inline void step_with_jacobian(const model::Coefficients& h, const model::State& x, double u, int substeps, double dt,
                        model::State& next, Mat6& jx, Vec6& ju) {
  const double x0[6] = {x.theta, x.alpha, x.beta, x.dtheta, x.dalpha, x.dbeta};
  AD v[6];
  for (int i = 0; i < 6; ++i) v[i] = AD(x0[i], 7, i);
  model::StateT<AD> s{v[0], v[1], v[2], v[3], v[4], v[5]};
  const AD ua(u, 7, 6);
  for (int k = 0; k < substeps; ++k) s = model::rk4_step<AD>(h, s, ua, dt);
  const AD* rows[6] = {&s.theta, &s.alpha, &s.beta, &s.dtheta, &s.dalpha, &s.dbeta};
  double out[6];
  for (int i = 0; i < 6; ++i) {
    out[i] = rows[i]->value();
    const Deriv& d = rows[i]->derivatives();
    for (int j = 0; j < 6; ++j) jx(i, j) = d.size() ? d[j] : 0.0;
    ju[i] = d.size() ? d[6] : 0.0;
  }
  next = {out[0], out[1], out[2], out[3], out[4], out[5]};
}

inline double sign(double v) { return v > 0 ? 1.0 : v < 0 ? -1.0 : 0.0; }

// Eq. (16), corrected form (env/reward.h), and its gradient with respect to the state and u.
inline double reward_with_gradient(const model::State& x, double u, model::Equilibrium ep, Vec6& dx, double& du) {
  const env::RewardFactors f = env::reward_factors(x, u, ep);
  const model::Target t = model::target_angles(ep);
  // Factors in the order u, theta, alpha, beta, dtheta, dalpha, dbeta and their derivatives.
  const double v[7] = {f.u, f.theta, f.alpha, f.beta, f.dtheta, f.dalpha, f.dbeta};
  const double d[7] = {-0.005 * sign(u) * f.u,          -0.5 * std::sin(x.theta),
                       -0.5 * std::sin(x.alpha - t.alpha), -0.5 * std::sin(x.beta - t.beta),
                       -0.02 * sign(x.dtheta) * f.dtheta, -0.02 * sign(x.dalpha) * f.dalpha,
                       -0.02 * sign(x.dbeta) * f.dbeta};
  double prefix[8], suffix[8];  // products of the factors before / after k
  prefix[0] = suffix[7] = 1.0;
  for (int k = 0; k < 7; ++k) prefix[k + 1] = prefix[k] * v[k];
  for (int k = 6; k >= 0; --k) suffix[k] = suffix[k + 1] * v[k];
  double g[7];
  for (int k = 0; k < 7; ++k) g[k] = d[k] * prefix[k] * suffix[k + 1];
  du = g[0];
  dx << g[1], g[2], g[3], g[4], g[5], g[6];
  return prefix[7];
}

inline bool violates(const env::Limits& lim, const model::State& x) {
  const bool finite = std::isfinite(x.theta) && std::isfinite(x.alpha) && std::isfinite(x.beta) &&
                      std::isfinite(x.dtheta) && std::isfinite(x.dalpha) && std::isfinite(x.dbeta);
  return !finite || (lim.max_arm_speed > 0 && std::abs(x.dtheta) > lim.max_arm_speed) ||
         (lim.max_arm_angle > 0 && std::abs(x.theta) > lim.max_arm_angle) ||
         (lim.max_pendulum_speed > 0 &&
          (std::abs(x.dalpha) > lim.max_pendulum_speed || std::abs(x.dbeta) > lim.max_pendulum_speed));
}

// Adds the observation's part of dJ/dx at x to `adj` from dJ/do (`dobs`, every `stride` floats):
// o = (sin, cos) of each angle, then the rates times rate_scale (policy/observation.h).
template <class D>
inline void add_observation_adjoint(const model::State& s, const D& dobs, int col, double rate_scale, Vec6& adj) {
  adj[0] += dobs(0, col) * std::cos(s.theta) - dobs(1, col) * std::sin(s.theta);
  adj[1] += dobs(2, col) * std::cos(s.alpha) - dobs(3, col) * std::sin(s.alpha);
  adj[2] += dobs(4, col) * std::cos(s.beta) - dobs(5, col) * std::sin(s.beta);
  adj[3] += rate_scale * dobs(6, col);
  adj[4] += rate_scale * dobs(7, col);
  adj[5] += rate_scale * dobs(8, col);
}

// One live episode's step of the forward pass: the action a = tanh(y) of the network's output y,
// the model's step under u = u_max a with its Jacobians. False when the step violates a limit
// (`next` is then the violating state).
inline bool forward_step(const model::Coefficients& h, const env::EnvOptions& e, const model::State& x, float y,
                         float& action, double& u, model::State& next, Mat6& jx, Vec6& ju) {
  const double a = std::tanh(static_cast<double>(y));
  action = static_cast<float>(a);
  u = a * e.u_max;
  step_with_jacobian(h, x, u, e.substeps, e.dt, next, jx, ju);
  return !violates(e.limits, next);
}

// The adjoint back through one live step whose reward weighs `discount`: `adj` holds dJ/dx' (the
// later steps' part) and becomes the model's part of dJ/dx; returns dJ/dy for the network's
// output y (a = tanh(y)).
inline double backward_step(Vec6& adj, const Vec6& rx, double ru, const Mat6& jx, const Vec6& ju, double action,
                            double u_max, double discount) {
  const Vec6 l = adj + discount * rx;
  const double g = discount * ru + l.dot(ju);
  adj = jx.transpose() * l;
  return g * u_max * (1.0 - action * action);
}

}  // namespace rdip::apg::detail
