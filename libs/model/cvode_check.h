// The CVODE check: the same initial state and held-input sequence through the paper's RK4 and
// through CVODE, and how far they part. Simulation workers run it on sampled episodes and
// publish the report as a metric; a growing divergence flags a dt or a model that RK4 no longer
// integrates faithfully.
#pragma once

#include "core/result.h"
#include "model/simulate.h"

namespace rdip::model {

struct DivergenceOptions {
  double dt = 1e-3;               // RK4 step under test
  double sample = 1e-3;           // comparison period, a multiple of dt
  CvodeOptions cvode;             // the reference
  double angle_threshold = 1e-3;  // [rad] on theta, alpha, beta
  double rate_threshold = 1e-2;   // [rad/s] on the three rates
};

struct DivergenceReport {
  double duration = 0;
  double max_angle_error = 0;  // [rad], max over samples and angles
  double max_rate_error = 0;   // [rad/s]
  bool exceeded = false;       // either threshold passed
  double time_to_exceed = -1;  // first sample time where it did; -1 when never
  int samples = 0;
};

Result<DivergenceReport> cvode_check(const Coefficients& h, const State& x0,
                                     const InputSignal& input, double duration,
                                     const DivergenceOptions& options = {});

}  // namespace rdip::model
