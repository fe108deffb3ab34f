// Bounded nonlinear trajectory fitting of the parameter set (paper §2.2, the fmincon step) with
// Ceres Solver: minimise the simulated-versus-measured error of alpha and beta over one or more
// recordings, within Table 1's bounds, starting from the least-squares and CAD values.
//
// Each recording is cut into segments of `segment` seconds; each segment is simulated (Eq. 6,
// RK4 at the recording's period) from the measured state at its start under the measured arm
// acceleration, and contributes its alpha and beta errors every `residual_step` seconds. Short
// segments keep the problem smooth where the pendulums are chaotic (long open-loop horizons
// make the cost surface rugged); long ones see the slow damping.
// The identifiability report (identifiability.h) comes from the Jacobian at the solution.
#pragma once

#include <string>
#include <vector>

#include "core/result.h"
#include "model/params.h"
#include "sysid/dataset.h"

namespace rdip::sysid {

struct FreeParameter {
  std::string name;  // a model::Params field
  double lower, upper;
};

// Table 1's bounds for the parameters it frees: the inertia tensors in [0, 1e-2] kg m^2 and the
// damping in [3e-7, 1e-4] N m s/rad; masses and lengths are measured (lower = upper in Table 1).
std::vector<FreeParameter> table1_free_parameters();

// The lengths a ruler or CAD gives (l1, l2, L1, R1, r1, r2), freed within `bound` (a fraction)
// of their values in `start`: for a rig whose geometry is uncertain (issue 26). A length the
// data does not see shows as undetermined in the identifiability report.
std::vector<FreeParameter> length_parameters(const model::Params& start, double bound);
const std::vector<std::string>& length_names();

struct FitOptions {
  std::vector<FreeParameter> free = table1_free_parameters();
  double segment = 2.0;         // [s]
  double residual_step = 0.01;  // [s]
  int max_iterations = 100;
  double function_tolerance = 1e-10;
  std::vector<std::string> validate(const model::Params& start) const;
};

// Trajectory error of a parameter set on the data, with the same segments as the fit.
struct TrajectoryError {
  double rms_alpha = 0, rms_beta = 0;  // [rad]
  double max_alpha = 0, max_beta = 0;  // [rad]
  std::size_t residuals = 0;
};
TrajectoryError trajectory_error(const std::vector<Dataset>& data, const model::Params& p, double segment,
                                 double residual_step);

struct FitResult {
  model::Params start, fitted;
  double cost_start = 0, cost_final = 0;  // Ceres' cost: half the sum of squared residuals [rad^2]
  TrajectoryError error_start, error_final;
  int iterations = 0;
  std::string termination;   // Ceres' brief report
  std::vector<std::string> at_bound;  // free parameters that ended on a bound
  // Jacobian of the residuals [rad] with respect to the free parameters at the solution, each
  // column per change of its parameter by `scales[i]` (its start value's magnitude, so a column is
  // roughly d r / d ln p): input to the identifiability report.
  std::vector<double> jacobian;  // row-major, residuals x free
  std::size_t residuals = 0;
  std::vector<double> scales;
};

// Errors: invalid options, a start outside the bounds (it is clamped into them first, and only a
// bound pair with lower > upper is an error), a simulation that goes non-finite, Ceres failing.
Result<FitResult> fit_trajectories(const std::vector<Dataset>& data, const model::Params& start, const FitOptions& o = {});

}  // namespace rdip::sysid
