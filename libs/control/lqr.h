// LQR stabiliser about the equilibria (Table 3) of the linearised model (model::linearize):
// the input held for one control period (zero-order hold, 10 ms: the controller's rate), the
// discrete-time algebraic Riccati equation solved by fixed-point iteration, u = -K e with
// e = (wrap(theta), wrap(alpha - alpha*), wrap(beta - beta*), theta', alpha', beta').
// Values only: thread-compatible, no allocation in gain()/control().
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "core/result.h"
#include "model/dynamics.h"
#include "model/linearize.h"

namespace rdip::control {

struct LqrOptions {
  // State weights (theta, alpha, beta, theta', alpha', beta') and the input weight. The angles
  // of the pendulums dominate; the arm angle is weighted lightly so it returns slowly to 0.
  std::array<double, 6> q = {1.0, 100.0, 100.0, 0.1, 1.0, 1.0};
  double r = 0.1;
  double dt = 0.01;       // zero-order-hold period [s]
  double u_max = 50.0;    // |u| clamp [rad/s^2]
  int max_iterations = 200000;
  double tolerance = 1e-10;  // relative change of P at convergence
  // Robust to the plant's error (robust_lqr.h): 0 designs on the model alone (the classic LQR);
  // s > 0 refines each gain for plants with every parameter but g off by up to +-s.
  double robust_spread = 0.0;
  int robust_samples = 32;      // sampled plants, beside the design model
  int robust_iterations = 100;  // BFGS iterations per continuation step

  std::vector<std::string> validate() const;
};

using Gain = Eigen::Matrix<double, 1, 6>;

struct Discretization {
  model::Matrix6 Ad;
  model::Vector6 Bd;
};
// Zero-order-hold discretisation: exp([[A, B], [0, 0]] dt).
Discretization discretize(const model::Linearization& lin, double dt);

// The DARE's stabilising solution for (Ad, Bd, Q, R): the gain K and the cost-to-go matrix P
// (the closed loop's Lyapunov function e'Pe); an error when the iteration does not converge.
struct Dlqr {
  Gain K;
  model::Matrix6 P;
};
Result<Dlqr> dlqr(const Discretization& d, const LqrOptions& o);

// e = x - x* with the angles wrapped to [-pi, pi).
model::Vector6 state_error(const model::State& x, model::Equilibrium ep);

// LQR gains for all four equilibria, computed once.
class LqrController {
 public:
  static Result<LqrController> create(const model::Params& params, const LqrOptions& o);
  // u = clamp(-K e, +-u_max).
  double control(const model::State& x, model::Equilibrium ep) const;
  const Gain& gain(model::Equilibrium ep) const { return k_[static_cast<int>(ep)]; }
  // e'Pe / c*, where c* = u_max^2 / (K P^-1 K') is the largest level of the Lyapunov function
  // whose ellipsoid lies where the LQR does not saturate (|K e| <= u_max): below 1 the linearised
  // closed loop stays unsaturated and converges, so the level is where the LQR can catch.
  double catch_level(const model::State& x, model::Equilibrium ep) const;
  // Spectral radius of Ad - Bd K (below 1: the closed loop is stable).
  double closed_loop_radius(model::Equilibrium ep) const { return radius_[static_cast<int>(ep)]; }

 private:
  LqrController() = default;
  std::array<Gain, 4> k_;
  std::array<model::Matrix6, 4> p_;
  std::array<double, 4> level_{};  // c* per equilibrium
  std::array<double, 4> radius_{};
  double u_max_ = 50.0;
};

// True when x is near enough to ep for the LQR to catch it (the fallback's switching region):
// both pendulum angle errors below angle_tol and both pendulum rates below rate_tol.
bool in_catch_region(const model::State& x, model::Equilibrium ep, double angle_tol = 0.35,
                     double rate_tol = 4.0);

}  // namespace rdip::control
