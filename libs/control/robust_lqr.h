// A catch LQR that holds on plants near the one it was designed for (LqrOptions::robust_spread).
// The classic LQR (lqr.h) is optimal for its design model and no more: on Table 2's EP3 with every
// parameter off by up to +-10 % its closed loop has a mode slower than 2 s in ~5 % of plants and is
// unstable in ~0.5 % (R1 against r1, whose difference is 2.8 mm at Table 2, decides it), and the
// arm then swings for the whole trial under the pendulums it holds upright.
//
// The refinement: K minimises the mean over sampled plants of the LQR cost tr(P_m(K) S0), where
// P_m(K) is plant m's cost-to-go under u = -K e (the discrete Lyapunov equation), S0 = P0^-1 / 6
// the shape of the nominal catch ellipsoid (so the nominal LQR's cost on its own model is 1), the
// plants the design model with each parameter but g times (1 + f (U(-s, s))) and the design model
// itself. The spread is reached by continuation (f = 1/4, 1/2, 3/4, 1), each step by BFGS from
// the last gain, so every plant stays stable on the way (the gradient: Fazel et al. 2018, Lemma 1,
// d tr(P S0)/dK = 2 ((R + B'PB) K - B'PA) S_K, S_K the closed loop's state covariance).
// Deterministic: the plants come from a fixed seed.
#pragma once

#include "control/lqr.h"
#include "core/result.h"
#include "model/params.h"

namespace rdip::control {

struct RobustGain {
  Gain K;
  model::Matrix6 P;        // the design model's cost-to-go under K (the catch region's shape)
  double nominal_cost = 0;  // the classic LQR's mean cost over the plants (inf when one is unstable)
  double cost = 0;          // K's
  double worst_radius = 0;  // the largest closed-loop spectral radius over the plants under K
};

// K for equilibrium `ep` of `params`, from the classic solution `classic` (dlqr's). Errors: no
// gain found that keeps every sampled plant stable.
Result<RobustGain> robust_gain(const model::Params& params, model::Equilibrium ep, const LqrOptions& o,
                               const Dlqr& classic);

// The refinement's objective at gain K (the mean cost over the sampled plants) and, with `grad`,
// its gradient in K; an error when a plant's loop is not stable under K.
Result<double> robust_cost(const model::Params& params, model::Equilibrium ep, const LqrOptions& o, const Dlqr& classic,
                           const Gain& K, Gain* grad = nullptr);

// The cost-to-go P of (Ad, Bd) under u = -K e with weights o.q, o.r (the discrete Lyapunov
// equation P = Q + K'RK + (A - BK)' P (A - BK)); an error when A - BK is not stable.
Result<model::Matrix6> closed_loop_cost(const Discretization& d, const Gain& K, const LqrOptions& o);

}  // namespace rdip::control
