// Linearisation of Eq. (6) about any state and input: x' ~ A dx + B du, exact to rounding
// (forward-mode automatic differentiation of the same templated dynamics, not finite differences).
#pragma once

#include <Eigen/Core>

#include "model/dynamics.h"

namespace rdip::model {

using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

struct Linearization {
  Matrix6 A;
  Vector6 B;
};

Linearization linearize(const Coefficients& h, const State& x, double u);

inline Vector6 to_vector(const State& x) {
  Vector6 v;
  v << x.theta, x.alpha, x.beta, x.dtheta, x.dalpha, x.dbeta;
  return v;
}
inline State to_state(const Vector6& v) { return {v[0], v[1], v[2], v[3], v[4], v[5]}; }

}  // namespace rdip::model
