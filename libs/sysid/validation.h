// Open-loop validation (paper Fig. 3): simulate a recording's measured arm motion through the
// model from its measured initial state and compare alpha and beta with what was measured.
#pragma once

#include <vector>

#include "core/result.h"
#include "model/params.h"
#include "sysid/dataset.h"
#include "sysid/fit.h"

namespace rdip::sysid {

struct Validation {
  std::vector<double> t, theta, u, alpha_measured, beta_measured, alpha_simulated, beta_simulated;
  TrajectoryError open_loop;  // one simulation over the whole recording
  TrajectoryError segmented;  // restarted from the measurement every `segment` seconds (as the fit)
  double segment = 0;
};

// From 0.1 s in (past the filter's edge transient) to 0.1 s before the end. Errors: invalid
// parameters, a recording too short, a simulation that goes non-finite.
Result<Validation> validate_model(const Dataset& d, const model::Params& p, double segment = 2.0);

}  // namespace rdip::sysid
