// A recording made ready for identification: checked (recording.h), sampled uniformly, and
// every angle differentiated with the stated filter (derivatives.h). The arm's measured
// acceleration theta'' is the model's input u (Eq. 6): the rig's arm follows the command through
// a velocity loop, so the command itself is not what the pendulums feel.
#pragma once

#include <string>
#include <vector>

#include "core/result.h"
#include "model/dynamics.h"
#include "sysid/derivatives.h"
#include "sysid/recording.h"

namespace rdip::sysid {

struct Dataset {
  std::string name;  // where it came from (file name), for messages and reports
  double dt = 1e-3;  // sample period [s]
  std::vector<double> t;
  Derivatives theta, alpha, beta;  // x, x', x'' of each angle
  std::size_t size() const { return t.size(); }
  model::State state(std::size_t k) const {
    return {theta.x[k], alpha.x[k], beta.x[k], theta.dx[k], alpha.dx[k], beta.dx[k]};
  }
  double u(std::size_t k) const { return theta.ddx[k]; }
};

// Samples the bridge missed (intervals of a whole number of periods, as check_recording allows)
// are filled by linear interpolation. Errors: the recording's check_recording problems, an
// interval that is not a whole number of periods (within 5 %), bad filter options.
Result<Dataset> make_dataset(const Recording& r, const std::string& name, const DerivativeOptions& o = {},
                             const RecordingChecks& checks = {});

}  // namespace rdip::sysid
