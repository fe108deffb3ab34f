#include "estimation/observer.h"

#include <algorithm>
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
  if (!(rest_bandwidth >= 0 && rest_bandwidth <= kMaxBandwidth))
    p.push_back("observer_rest_bandwidth must be in [0, " + format_number(kMaxBandwidth) + "] rad/s (0: off), got " +
                format_number(rest_bandwidth));
  if (!(fast_counts > 0 && fast_counts <= 1e4))
    p.push_back("observer_fast_counts must be in (0, 10000] counts, got " + format_number(fast_counts));
  if (!(dead_zone >= 0 && dead_zone <= 10))
    p.push_back("observer_dead_zone must be in [0, 10] counts, got " + format_number(dead_zone));
  if (!(rest_arm_speed >= 0 && rest_arm_speed <= 100))
    p.push_back("observer_rest_arm_speed must be in [0, 100] rad/s (0: off), got " + format_number(rest_arm_speed));
  if (!(fast_hold >= 0 && fast_hold <= 10))
    p.push_back("observer_fast_hold must be in [0, 10] s, got " + format_number(fast_hold));
  for (int i = 0; i < 3; ++i)
    if (!(resolution[i] >= 0 && resolution[i] < 1))
      p.push_back("observer_resolution[" + std::to_string(i) + "] must be in [0, 1) rad per count (0: exact), got " +
                  format_number(resolution[i]));
  return p;
}

StateObserver::StateObserver(const model::Coefficients& h, const ObserverConfig& config) : h_(h), config_(config) {
  for (int i = 0; i < 3; ++i)
    fast_innovation_[i] = config.resolution[i] > 0 ? config.fast_counts * config.resolution[i] : INFINITY,
    dead_zone_[i] = config.dead_zone * config.resolution[i];
  fast_left_ = config.fast_hold;
}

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

// Correction: the gains of two eigenvalues at p = exp(-ω dt) per axis (observer.h), ω the
// bandwidth or, adaptive() and no innovation beyond fast_counts (nor the arm faster than
// rest_arm_speed) within fast_hold, rest_bandwidth.
const model::State& StateObserver::correct(double dt, const model::State& predicted, double theta, double alpha,
                                           double beta) {
  if (!(dt > 0)) return x_;
  if (dt != gain_dt_) {
    const auto gains = [dt](double omega, double& l1, double& l2) {
      const double p = std::exp(-omega * dt);
      l1 = 1.0 - p * p;
      l2 = (1.0 - p) * (1.0 - p) / dt;
    };
    gains(config_.bandwidth, l1_, l2_);
    gains(config_.rest_bandwidth, rest_l1_, rest_l2_);
    gain_dt_ = dt;
  }
  x_ = predicted;
  double e[3] = {theta - x_.theta, alpha - x_.alpha, beta - x_.beta};
  if (config_.dead_zone > 0)
    for (int i = 0; i < 3; ++i) e[i] += 0.5 * config_.resolution[i];  // from the count's middle
  double l1 = l1_, l2 = l2_;
  if (config_.adaptive()) {
    // Surprised by an angle, or the arm not at rest (its predicted rate).
    const bool by_angle = std::abs(e[0]) > fast_innovation_[0] || std::abs(e[1]) > fast_innovation_[1] ||
                          std::abs(e[2]) > fast_innovation_[2];
    const bool by_arm = !by_angle && config_.rest_arm_speed > 0 && std::abs(x_.dtheta) > config_.rest_arm_speed;
    const bool surprised = by_angle || by_arm;
    fast_left_ = surprised ? config_.fast_hold : std::max(0.0, fast_left_ - dt);
    if (!surprised && fast_left_ <= 0) l1 = rest_l1_, l2 = rest_l2_;
    ++counts_.samples;
    counts_.fast += surprised || fast_left_ > 0;
    counts_.by_angle += by_angle, counts_.by_arm += by_arm;
  }
  if (config_.dead_zone > 0)
    for (int i = 0; i < 3; ++i) e[i] = e[i] > dead_zone_[i] ? e[i] - dead_zone_[i] : e[i] < -dead_zone_[i] ? e[i] + dead_zone_[i] : 0.0;
  x_.theta += l1 * e[0], x_.dtheta += l2 * e[0];
  x_.alpha += l1 * e[1], x_.dalpha += l2 * e[1];
  x_.beta += l1 * e[2], x_.dbeta += l2 * e[2];
  return x_;
}

const model::State& StateObserver::update(double dt, double u, double theta, double alpha, double beta) {
  return correct(dt, predict(dt, u), theta, alpha, beta);
}

}  // namespace rdip::estimation
