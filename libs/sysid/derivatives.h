// Rates and accelerations from sampled angles (paper §2.2: "alpha'' via the central difference
// method"). The stated filter: a 2nd-order Butterworth low-pass run forward and backward
// (zero phase, so the derivatives are not delayed; 4th-order magnitude roll-off), then central
// differences: x'(k) = (x(k+1) - x(k-1)) / 2dt, x''(k) = (x(k+1) - 2x(k) + x(k-1)) / dt^2.
// At 1 kHz and 15 Hz the filter passes the pendulums' modes (0.9 and 2.1 Hz about EP0) within
// 1e-4 and takes the encoders' quantisation steps down to ~0.3 rad/s^2 in x''.
#pragma once

#include <string>
#include <vector>

#include "core/result.h"

namespace rdip::sysid {

struct DerivativeOptions {
  double cutoff_hz = 15.0;  // Butterworth corner; 0 disables the filter (raw central differences)
  std::vector<std::string> validate(double sample_rate_hz) const;
};

struct Derivatives {
  std::vector<double> x, dx, ddx;  // filtered signal, first and second derivative
};

// Samples at a uniform period dt (the recording checks enforce it). The two end samples get
// one-sided values; callers trim a margin at both ends anyway (the filter's edge transient).
Result<Derivatives> differentiate(const std::vector<double>& x, double dt, const DerivativeOptions& o = {});

// The zero-phase filter alone (reflected padding at both ends against the edge transient).
std::vector<double> filtfilt_lowpass(const std::vector<double>& x, double dt, double cutoff_hz);

}  // namespace rdip::sysid
