#include "estimation/observer.h"

#include <cmath>

#include "core/format.h"
#include "model/fast_trig.h"

namespace rdip::estimation {

std::vector<std::string> ObserverConfig::validate() const {
  std::vector<std::string> p;
  if (!(bandwidth > 0 && bandwidth <= kMaxBandwidth))
    p.push_back("observer_bandwidth must be in (0, " + format_number(kMaxBandwidth) + "] rad/s, got " +
                format_number(bandwidth));
  if (!(max_step > 0 && max_step <= 0.01))
    p.push_back("observer_max_step must be in (0, 0.01] s, got " + format_number(max_step));
  return p;
}

StateObserver::StateObserver(const model::Coefficients& h, const ObserverConfig& config) : h_(h), config_(config) {}

int StateObserver::substeps(double dt) const { return static_cast<int>(std::ceil(dt / config_.max_step - 1e-9)); }

// Prediction: Eq. (6) over dt in equal RK4 sub-steps of at most max_step (FastTrig: a few ulp
// from std::sin, and faster; the bridge and the environment's SIMD kernel share it).
model::State StateObserver::predict(double dt, double u) const {
  if (!(dt > 0)) return x_;
  const int n = substeps(dt);
  const double h = dt / n;
  model::State x = x_;
  for (int s = 0; s < n; ++s) x = model::rk4_step<double, model::FastTrig>(h_, x, u, h);
  return x;
}

// Correction: the gains of two eigenvalues at p = exp(-ω dt) per axis (observer.h).
const model::State& StateObserver::correct(double dt, const model::State& predicted, double theta, double alpha,
                                           double beta) {
  if (!(dt > 0)) return x_;
  if (dt != gain_dt_) {
    const double p = std::exp(-config_.bandwidth * dt);
    l1_ = 1.0 - p * p;
    l2_ = (1.0 - p) * (1.0 - p) / dt;
    gain_dt_ = dt;
  }
  x_ = predicted;
  const double e[3] = {theta - x_.theta, alpha - x_.alpha, beta - x_.beta};
  x_.theta += l1_ * e[0], x_.dtheta += l2_ * e[0];
  x_.alpha += l1_ * e[1], x_.dalpha += l2_ * e[1];
  x_.beta += l1_ * e[2], x_.dbeta += l2_ * e[2];
  return x_;
}

const model::State& StateObserver::update(double dt, double u, double theta, double alpha, double beta) {
  return correct(dt, predict(dt, u), theta, alpha, beta);
}

}  // namespace rdip::estimation
