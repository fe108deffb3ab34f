// The CVODE check: the same initial state and held-input sequence through the paper's RK4 and
// through CVODE, and how far they part. Simulation workers run it on sampled episodes and
// publish the report as a metric; a growing divergence flags a dt or a model that RK4 no longer
// integrates faithfully.
//
// The reference knows its own error (issue 26): a second CVODE solve at tolerances
// `tighter` times smaller (never below kTightestRtol) estimates the reference's global error as
// their largest difference. When that estimate is not at least `judge_ratio` times below the
// divergence it found, the reference cannot tell RK4's error from its own, and the report says so.
#pragma once

#include <string>
#include <vector>

#include "core/result.h"
#include "model/simulate.h"

namespace rdip::model {

// Largest difference of two runs on the same grid: angles (unwrapped: a full turn of
// difference is a real one) and rates; a NaN counts as +inf.
struct Divergence {
  double angle = 0;  // [rad]
  double rate = 0;   // [rad/s]
};
Divergence max_divergence(const std::vector<Sample>& a, const std::vector<Sample>& b);

// The reference's own global error, estimated against a second solve at tolerances `tighter`
// times smaller than options.cvode's (rtol floored at kTightestRtol; the same order).
struct ReferenceError {
  Divergence error;
  double rtol = 0, atol = 0;  // of the tighter solve
};
Result<ReferenceError> estimate_reference_error(const Coefficients& h, const State& x0,
                                                const InputSignal& input, const SimOptions& options,
                                                const std::vector<Sample>& reference,
                                                double tighter = 100);

// Whether a reference whose own error is `reference` can judge a divergence `found` from it:
// on angles and on rates, the reference's error at most found / judge_ratio.
bool reference_judges(const Divergence& reference, const Divergence& found, double judge_ratio);

struct DivergenceOptions {
  double dt = 1e-3;               // RK4 step under test
  double sample = 1e-3;           // comparison period, a multiple of dt
  CvodeOptions cvode;             // the reference
  double angle_threshold = 1e-3;  // [rad] on theta, alpha, beta
  double rate_threshold = 1e-2;   // [rad/s] on the three rates
  bool estimate_reference = true; // the second, tighter solve (about doubles the cost)
  double tighter = 100;           // its tolerances: the reference's over this
  double judge_ratio = 100;       // the reference must be this much closer than RK4 to judge it
};

struct DivergenceReport {
  double duration = 0;
  double max_angle_error = 0;  // [rad], max over samples and angles
  double max_rate_error = 0;   // [rad/s]
  bool exceeded = false;       // either threshold passed
  double time_to_exceed = -1;  // first sample time where it did; -1 when never
  int samples = 0;
  // The reference's own estimated error (zero and reference_estimated false without the
  // estimate) and whether it is small enough to judge RK4 (reference_judges above).
  bool reference_estimated = false;
  ReferenceError reference;
  bool reference_judges_rk4 = false;
};

Result<DivergenceReport> cvode_check(const Coefficients& h, const State& x0,
                                     const InputSignal& input, double duration,
                                     const DivergenceOptions& options = {});

// One line in words: RK4's divergence, the reference's error, and whether it judges RK4.
std::string describe(const DivergenceReport& report);

}  // namespace rdip::model
