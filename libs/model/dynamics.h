// The RDIP equations of motion, paper Eqs. (1)-(6) with d2 corrected (ERRATA.md).
// A pure function of (coefficients, state, input), templated on the scalar so that the same
// code serves double, autodiff scalars (linearisation, Ceres) and SIMD lanes (batch_rk4).
#pragma once

#include <cmath>

#include "core/constants.h"
#include "model/params.h"

namespace rdip::model {

// x1..x6 of Eq. (6). alpha = 0 is pendulum 1 up; beta is pendulum 2 relative to pendulum 1.
template <class T>
struct StateT {
  T theta{}, alpha{}, beta{}, dtheta{}, dalpha{}, dbeta{};
};
using State = StateT<double>;

// x + a * k, field by field (the RK4 stage update).
template <class T, class S>
inline StateT<T> add_scaled(const StateT<T>& x, const S& a, const StateT<T>& k) {
  return {x.theta + a * k.theta,   x.alpha + a * k.alpha,   x.beta + a * k.beta,
          x.dtheta + a * k.dtheta, x.dalpha + a * k.dalpha, x.dbeta + a * k.dbeta};
}

// sin and cos through ADL, so autodiff scalars find their own overloads.
struct StdTrig {
  template <class T>
  static void sincos(const T& x, T& s, T& c) {
    using std::cos;
    using std::sin;
    s = sin(x);
    c = cos(x);
  }
};

// Pendulum accelerations (alpha'', beta'') for arm acceleration u = theta'' (Eqs. 2, 5).
// Only two sin/cos pairs are evaluated; the other angles follow by the addition theorems.
template <class T, class Trig = StdTrig>
inline void pendulum_accelerations(const Coefficients& h, const T& alpha, const T& beta,
                                   const T& dtheta, const T& dalpha, const T& dbeta, const T& u,
                                   T& ddalpha, T& ddbeta) {
  T sa, ca, sb, cb;
  Trig::sincos(alpha, sa, ca);
  Trig::sincos(beta, sb, cb);
  const T sab = sa * cb + ca * sb;        // sin(a+b)
  const T cab = ca * cb - sa * sb;        // cos(a+b)
  const T s2a = 2.0 * sa * ca;            // sin(2a)
  const T s2ab = sa * cab + ca * sab;     // sin(2a+b)
  const T s2a2b = 2.0 * sab * cab;        // sin(2a+2b)

  // Eq. (2)
  const T n1 = h.h1 * ca + h.h2 * cab;
  const T n2 = h.h2 * cab;
  const T m11 = h.h3 + h.h6 + 2.0 * h.h4 * cb;
  const T m12 = h.h6 + h.h4 * cb;  // = m21
  const double m22 = h.h6;
  const T w2 = dtheta * dtheta;
  const T d1 = -h.h4 * sb * (2.0 * dalpha * dbeta + dbeta * dbeta) - h.h5 * sa - h.h7 * sab +
               h.c1 * dalpha - w2 * (0.5 * h.h8 * s2a + h.h4 * s2ab + 0.5 * h.h9 * s2a2b);
  // ERRATA.md: sin(2a+b) is the corrected d2; sin(2a+2b) the printed one. Selected by arithmetic
  // (exact for the corrected form: x + 0 * y = x) so that SIMD lane loops stay branch-free.
  const double printed = h.printed_d2 ? 1.0 : 0.0;
  const T d2_rot = (s2ab - sb) + printed * (s2a2b - s2ab);
  const T d2 = h.h4 * sb * dalpha * dalpha - h.h7 * sab + h.c2 * dbeta -
               w2 * (0.5 * h.h9 * s2a2b + 0.5 * h.h4 * d2_rot);

  // Eq. (5)
  const T inv_phi = 1.0 / (m11 * m22 - m12 * m12);
  ddalpha = ((-m22 * n1 + m12 * n2) * u + (-m22 * d1 + m12 * d2)) * inv_phi;
  ddbeta = ((m12 * n1 - m11 * n2) * u + (m12 * d1 - m11 * d2)) * inv_phi;
}

// f(x, u) of Eq. (6).
template <class T, class Trig = StdTrig>
inline StateT<T> derivative(const Coefficients& h, const StateT<T>& x, const T& u) {
  StateT<T> dx;
  dx.theta = x.dtheta;
  dx.alpha = x.dalpha;
  dx.beta = x.dbeta;
  dx.dtheta = u;
  pendulum_accelerations<T, Trig>(h, x.alpha, x.beta, x.dtheta, x.dalpha, x.dbeta, u, dx.dalpha,
                                  dx.dbeta);
  return dx;
}

// One classic fourth-order Runge-Kutta step (ode4) with u held over the step.
template <class T, class Trig = StdTrig>
inline StateT<T> rk4_step(const Coefficients& h, const StateT<T>& x, const T& u, double dt) {
  const StateT<T> k1 = derivative<T, Trig>(h, x, u);
  const StateT<T> k2 = derivative<T, Trig>(h, add_scaled(x, 0.5 * dt, k1), u);
  const StateT<T> k3 = derivative<T, Trig>(h, add_scaled(x, 0.5 * dt, k2), u);
  const StateT<T> k4 = derivative<T, Trig>(h, add_scaled(x, dt, k3), u);
  const double w = dt / 6.0;
  StateT<T> out = add_scaled(x, w, k1);
  out = add_scaled(out, 2.0 * w, k2);
  out = add_scaled(out, 2.0 * w, k3);
  return add_scaled(out, w, k4);
}

// The four equilibria (Table 3). theta and all rates are zero at each.
enum class Equilibrium : int { kDownDown = 0, kDownUp = 1, kUpDown = 2, kUpUp = 3 };
struct Target {
  double alpha, beta;
};
inline Target target_angles(Equilibrium ep) {
  switch (ep) {
    case Equilibrium::kDownDown: return {-kPi, 0.0};
    case Equilibrium::kDownUp: return {-kPi, -kPi};
    case Equilibrium::kUpDown: return {0.0, -kPi};
    case Equilibrium::kUpUp: return {0.0, 0.0};
  }
  return {0.0, 0.0};
}
inline State equilibrium_state(Equilibrium ep) {
  const Target t = target_angles(ep);
  return {0.0, t.alpha, t.beta, 0.0, 0.0, 0.0};
}

// Angle wrapped to [-pi, pi).
inline double wrap_angle(double a) {
  a = std::fmod(a + kPi, kTwoPi);
  if (a < 0) a += kTwoPi;
  return a - kPi;
}

}  // namespace rdip::model
