// Per-pendulum least squares (paper §2.2, Eqs. 7-12) on free-swing data: the arm at rest, the
// pendulums swinging. M1, M2, l1, l2, L1 are measured (given); each pendulum yields (zeta1, zeta2)
// of Eq. (9) by Eq. (11), and Ixx and c by Eq. (12).
//
// The regressors come from Eq. (1) with theta' = theta'' = 0, so they are exact for our double
// pendulum rather than for the paper's single-pendulum simplification, and reduce to Eq. (9)
// with u = 0 when the other pendulum is absent or held:
//   pendulum 2 (row 2 of Eq. 1), phi = alpha + beta:
//     phi''   = zeta1 [sin(phi) - (L1/g)(cos(beta) alpha'' + sin(beta) alpha'^2)] - zeta2 beta'
//     zeta1 = h7/h6 = M2 g l2 / (Ixx2 + M2 l2^2),  zeta2 = c2 / (Ixx2 + M2 l2^2)
//   pendulum 1 (row 1 minus row 2), with c2 from pendulum 2:
//     alpha'' = zeta1 [sin(alpha) - (h4/h5)(cos(beta) phi'' - sin(beta) phi'^2) + (c2/h5) beta'] - zeta2 alpha'
//     zeta1 = h5/h3 = g (M1 l1 + M2 L1) / (Ixx1 + M1 l1^2 + M2 L1^2),  zeta2 = c1 / (Ixx1 + M1 l1^2 + M2 L1^2)
// Eq. (7)'s input term (zeta1/g) cos(alpha) u lacks the arm radius and Ixz (Eq. 2 has
// h1 = M1 l1 r1 - Ixz1): it is not used; samples with the arm moving are left out instead.
#pragma once

#include <string>
#include <vector>

#include "core/result.h"
#include "model/params.h"
#include "sysid/dataset.h"

namespace rdip::sysid {

struct LeastSquaresOptions {
  // [rad/s] |theta'| below this counts as the arm at rest. Not 0: a rig's velocity loop may leave
  // the arm creeping after a command it missed; the theta'^2 terms this neglects are then below
  // 1e-3 of gravity's.
  double max_arm_speed = 0.1;
  double max_arm_accel = 0.5;   // [rad/s^2] and |theta''| below this
  double settle = 0.2;          // [s] left out after the arm comes to rest (and at each end)
  double min_samples_time = 1.0;  // [s] of selected samples required per fit
};

struct PendulumEstimate {
  double zeta1 = 0, zeta2 = 0;  // Eq. (9)
  double Ixx = 0, c = 0;        // Eq. (12)
  double residual_rms = 0;      // of the Eq. (9) fit [rad/s^2]
  double target_rms = 0;        // of its left-hand side, for scale [rad/s^2]
  double condition = 0;         // 2-norm condition number of Y, columns scaled to unit length
  double zeta2_std = 0;         // standard error of zeta2 from the residual
  std::size_t samples = 0;
};

struct LeastSquaresResult {
  PendulumEstimate pendulum1, pendulum2;
  model::Params params;  // the given parameters with Ixx1, c1, Ixx2, c2 replaced
};

// Errors: too few free-swing samples (names how many seconds were found and what is needed),
// a degenerate regression (a pendulum that does not swing), an estimate outside physics
// (Ixx <= 0: the given M or l do not fit the data).
Result<LeastSquaresResult> identify_least_squares(const std::vector<Dataset>& data, const model::Params& given,
                                                  const LeastSquaresOptions& o = {});

}  // namespace rdip::sysid
