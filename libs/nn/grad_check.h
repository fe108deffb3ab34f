// Finite-difference gradient checks (in the spirit of Ceres' GradientChecker): compare an
// analytic gradient of a scalar function with central differences and report the worst relative
// error, |analytic - numeric| / max(|analytic|, |numeric|, floor * max_j |analytic_j|): entries
// far below the gradient's scale are compared against that scale instead of themselves.
//
// f is evaluated at x +- step e_i for every coordinate i (2 n calls). Evaluate f with the double
// instantiation of a layer (step ~1e-6, errors ~1e-9). To check a float32 layer, pass its
// analytic gradient with f still evaluated in double at the same point: that tests the float
// code path to float accuracy (~1e-6) without the noise of differencing in float, which with the
// larger steps float needs also crosses ReLU kinks. Keep inputs away from kinks (ReLU at 0,
// Huber at |d| = 1, the clamp bounds), where a central difference straddles two pieces.
#pragma once

#include <functional>
#include <iosfwd>

#include <Eigen/Core>

namespace rdip::nn {

struct GradCheckOptions {
  double step = 1e-6;
  double floor = 1e-3;  // relative to max |analytic|; see above
};

struct GradCheckReport {
  double max_rel_error = 0;
  double max_abs_error = 0;
  Eigen::Index worst_index = -1;  // coordinate of max_rel_error
  double analytic_at_worst = 0;
  double numeric_at_worst = 0;
  Eigen::Index checked = 0;
};

std::ostream& operator<<(std::ostream& out, const GradCheckReport& report);

GradCheckReport check_gradient(const std::function<double(const Eigen::VectorXd&)>& f,
                               const Eigen::VectorXd& x, const Eigen::VectorXd& analytic,
                               const GradCheckOptions& options = {});

}  // namespace rdip::nn
