// Energy bookkeeping in the arm's frame (ERRATA.md). With theta prescribed, the pendulums'
// Lagrangian is L = 1/2 q'^T M q' + theta' (n1 a' + n2 b') + 1/2 theta'^2 J(a, b) - V(a, b),
// q = (alpha, beta). Its Jacobi integral E = 1/2 q'^T M q' + V - 1/2 theta'^2 J is conserved when
// theta' is constant and c1 = c2 = 0; in general dE/dt = input power - damping loss (below).
// J's constant part (the pendulums' inertia about the arm axis at alpha = 0) does not enter the
// dynamics, and is taken as 0: E and the input power are both defined with the same J.
#pragma once

#include <cmath>

#include "model/dynamics.h"

namespace rdip::model {

// J(alpha, beta) without its constant part.
inline double arm_frame_inertia(const Coefficients& h, double alpha, double beta) {
  const double sa = std::sin(alpha), sab = std::sin(alpha + beta);
  return h.h8 * sa * sa + h.h9 * sab * sab + 2.0 * h.h4 * sa * sab;
}

// The Jacobi integral E(x) [J].
inline double jacobi_integral(const Coefficients& h, const State& x) {
  const double cb = std::cos(x.beta);
  const double m11 = h.h3 + h.h6 + 2.0 * h.h4 * cb, m12 = h.h6 + h.h4 * cb, m22 = h.h6;
  const double kinetic = 0.5 * (m11 * x.dalpha * x.dalpha + 2.0 * m12 * x.dalpha * x.dbeta +
                                m22 * x.dbeta * x.dbeta);
  const double potential = h.h5 * std::cos(x.alpha) + h.h7 * std::cos(x.alpha + x.beta);
  return kinetic + potential - 0.5 * x.dtheta * x.dtheta * arm_frame_inertia(h, x.alpha, x.beta);
}

// Max over a run's samples (anything with a State .x) of |E(x) - E(x0)| / |E(x0)|: the drift of
// a conserved Jacobi integral (constant theta', c1 = c2 = 0), as the integrators' tests measure it.
template <class Samples>
double jacobi_drift(const Coefficients& h, const State& x0, const Samples& run) {
  const double e0 = jacobi_integral(h, x0);
  double drift = 0;
  for (const auto& s : run) drift = std::fmax(drift, std::abs(jacobi_integral(h, s.x) - e0) / std::abs(e0));
  return drift;
}

// dE/dt = input - damping, with input = -u (n1 a' + n2 b' + theta' J) the work of the arm's
// acceleration and damping = c1 a'^2 + c2 b'^2 >= 0 the Rayleigh dissipation.
struct PowerBalance {
  double input;    // [W]
  double damping;  // [W], >= 0
  double net() const { return input - damping; }
};
inline PowerBalance power_balance(const Coefficients& h, const State& x, double u) {
  const double ca = std::cos(x.alpha), cab = std::cos(x.alpha + x.beta);
  const double n1 = h.h1 * ca + h.h2 * cab, n2 = h.h2 * cab;  // Eq. (2)
  const double J = arm_frame_inertia(h, x.alpha, x.beta);
  return {-u * (n1 * x.dalpha + n2 * x.dbeta + x.dtheta * J),
          h.c1 * x.dalpha * x.dalpha + h.c2 * x.dbeta * x.dbeta};
}

}  // namespace rdip::model
