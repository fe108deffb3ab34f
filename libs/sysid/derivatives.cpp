#include "sysid/derivatives.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/constants.h"
#include "core/format.h"

namespace rdip::sysid {

namespace {


struct Biquad {
  double b0, b1, b2, a1, a2;  // y = b0 x + b1 x1 + b2 x2 - a1 y1 - a2 y2
};

// 2nd-order Butterworth low-pass by the bilinear transform with the corner prewarped.
Biquad butterworth(double dt, double fc) {
  const double k = std::tan(kPi * fc * dt);
  const double q = std::sqrt(2.0);
  const double norm = 1.0 / (1.0 + q * k + k * k);
  Biquad f;
  f.b0 = k * k * norm;
  f.b1 = 2.0 * f.b0;
  f.b2 = f.b0;
  f.a1 = 2.0 * (k * k - 1.0) * norm;
  f.a2 = (1.0 - q * k + k * k) * norm;
  return f;
}

// One pass, started in the steady state of the first sample (no step at the start).
void run(const Biquad& f, std::vector<double>& x) {
  if (x.empty()) return;
  double x1 = x[0], x2 = x[0], y1 = x[0], y2 = x[0];
  for (double& v : x) {
    const double y = f.b0 * v + f.b1 * x1 + f.b2 * x2 - f.a1 * y1 - f.a2 * y2;
    x2 = x1, x1 = v, y2 = y1, y1 = y;
    v = y;
  }
}

}  // namespace

std::vector<std::string> DerivativeOptions::validate(double sample_rate_hz) const {
  if (cutoff_hz == 0) return {};
  if (!(cutoff_hz > 0 && cutoff_hz < 0.45 * sample_rate_hz))
    return {"filter cutoff must be in (0, " + format_number(0.45 * sample_rate_hz, 4) + ") Hz (below Nyquist), got " +
            format_number(cutoff_hz)};
  return {};
}

std::vector<double> filtfilt_lowpass(const std::vector<double>& x, double dt, double cutoff_hz) {
  const std::size_t n = x.size();
  if (n < 3 || cutoff_hz <= 0) return x;
  // Odd reflection about each end sample keeps value and slope continuous there.
  const std::size_t pad = std::min<std::size_t>(n - 1, static_cast<std::size_t>(std::ceil(3.0 / (cutoff_hz * dt))));
  std::vector<double> y;
  y.reserve(n + 2 * pad);
  for (std::size_t i = pad; i >= 1; --i) y.push_back(2 * x[0] - x[i]);
  y.insert(y.end(), x.begin(), x.end());
  for (std::size_t i = 1; i <= pad; ++i) y.push_back(2 * x[n - 1] - x[n - 1 - i]);
  const Biquad f = butterworth(dt, cutoff_hz);
  run(f, y);
  std::reverse(y.begin(), y.end());
  run(f, y);
  std::reverse(y.begin(), y.end());
  return {y.begin() + static_cast<std::ptrdiff_t>(pad), y.begin() + static_cast<std::ptrdiff_t>(pad + n)};
}

Result<Derivatives> differentiate(const std::vector<double>& x, double dt, const DerivativeOptions& o) {
  if (!(dt > 0)) return Error{"sample period must be > 0"};
  if (x.size() < 3) return Error{"need at least 3 samples to differentiate, got " + std::to_string(x.size())};
  if (auto p = o.validate(1.0 / dt); !p.empty()) return Error{p.front()};
  Derivatives d;
  d.x = filtfilt_lowpass(x, dt, o.cutoff_hz);
  const std::size_t n = x.size();
  d.dx.resize(n);
  d.ddx.resize(n);
  for (std::size_t k = 1; k + 1 < n; ++k) {
    d.dx[k] = (d.x[k + 1] - d.x[k - 1]) / (2 * dt);
    d.ddx[k] = (d.x[k + 1] - 2 * d.x[k] + d.x[k - 1]) / (dt * dt);
  }
  d.dx[0] = (d.x[1] - d.x[0]) / dt, d.dx[n - 1] = (d.x[n - 1] - d.x[n - 2]) / dt;
  d.ddx[0] = d.ddx[1], d.ddx[n - 1] = d.ddx[n - 2];
  return d;
}

}  // namespace rdip::sysid
