#include "sysid/fit_quality.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace rdip::sysid {

namespace {

// Smallest change between consecutive samples above the CSV's print resolution (%.9g of ~3 rad).
double smallest_step(const std::vector<Sample>& s, double Sample::*angle) {
  double q = INFINITY;
  for (std::size_t k = 1; k < s.size(); ++k) {
    const double d = std::abs(s[k].*angle - s[k - 1].*angle);
    if (d > 1e-7) q = std::min(q, d);
  }
  return std::isfinite(q) ? q : 0.0;
}

double rms_about(const std::vector<Sample>& s, double Sample::*angle, const std::vector<double>& filtered) {
  const std::size_t n = std::min(s.size(), filtered.size());
  double sum = 0;
  for (std::size_t k = 0; k < n; ++k) sum += (s[k].*angle - filtered[k]) * (s[k].*angle - filtered[k]);
  return n ? std::sqrt(sum / static_cast<double>(n)) : 0.0;
}

}  // namespace

double MeasurementFloor::alpha() const { return std::max(alpha_step, alpha_noise); }
double MeasurementFloor::beta() const { return std::max(beta_step, beta_noise); }

MeasurementFloor measurement_floor(const std::vector<Recording>& recordings, const std::vector<Dataset>& data) {
  MeasurementFloor f;
  for (std::size_t i = 0; i < std::min(recordings.size(), data.size()); ++i) {
    const auto& s = recordings[i].samples;
    f.alpha_step = std::max(f.alpha_step, smallest_step(s, &Sample::alpha));
    f.beta_step = std::max(f.beta_step, smallest_step(s, &Sample::beta));
    // A recording with lost samples has fewer rows than its dataset: compare only when aligned.
    if (s.size() == data[i].size()) {
      f.alpha_noise = std::max(f.alpha_noise, rms_about(s, &Sample::alpha, data[i].alpha.x));
      f.beta_noise = std::max(f.beta_noise, rms_about(s, &Sample::beta, data[i].beta.x));
    }
  }
  return f;
}

FitQuality assess_fit(const TrajectoryError& e, const MeasurementFloor& floor, const FitQualityOptions& o) {
  FitQuality q;
  q.floor = floor;
  q.alpha_ratio = floor.alpha() > 0 ? e.rms_alpha / floor.alpha() : INFINITY;
  q.beta_ratio = floor.beta() > 0 ? e.rms_beta / floor.beta() : INFINITY;
  q.fits = q.alpha_ratio <= o.max_floor_ratio && q.beta_ratio <= o.max_floor_ratio;
  if (!q.fits) {
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "the model does not fit the data: the fit's rms error (alpha %.3g, beta %.3g mrad) is %.3g and %.3g "
                  "times what the encoders' resolution and noise explain (%.3g, %.3g mrad; more than %.3g is a misfit): "
                  "a parameter held at Table 2 is off (give every length and mass you can measure, or --fit-lengths), "
                  "and the standard errors below do not measure how far the parameters are off",
                  1e3 * e.rms_alpha, 1e3 * e.rms_beta, q.alpha_ratio, q.beta_ratio, 1e3 * floor.alpha(),
                  1e3 * floor.beta(), o.max_floor_ratio);
    q.warning = buf;
  }
  return q;
}

}  // namespace rdip::sysid
