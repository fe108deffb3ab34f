#include "estimation/compensated_difference.h"

#include <algorithm>

namespace rdip::estimation {

CompensatedDifference::CompensatedDifference(const model::Coefficients& h, int window)
    : h_(h), window_(std::clamp(window, 1, kMaxWindow - 1)) {}

void CompensatedDifference::reset(const model::State& x) {
  x_ = x;
  head_ = 1, filled_ = 1;
  t_[0] = 0.0;
  y_[0] = {x.theta, x.alpha, x.beta};
  dv_[0] = {0.0, 0.0, 0.0};
}

const model::State& CompensatedDifference::update(double dt, double u, double theta, double alpha, double beta) {
  if (!(dt > 0)) return x_;
  const model::State p = model::rk4_step(h_, x_, u, dt);
  const int k = head_;
  const int prev = (k + kMaxWindow - 1) % kMaxWindow;
  t_[k] = t_[prev] + dt;
  y_[k] = {theta, alpha, beta};
  dv_[k] = {u * dt, p.dalpha - x_.dalpha, p.dbeta - x_.dbeta};
  head_ = (k + 1) % kMaxWindow;
  filled_ = std::min(filled_ + 1, kMaxWindow);
  if (filled_ <= window_) {  // the window is not full yet: the model's prediction
    x_ = p;
    x_.theta = theta, x_.alpha = alpha, x_.beta = beta;
    return x_;
  }
  const int old = (k + kMaxWindow - window_) % kMaxWindow;
  const double span = t_[k] - t_[old];
  std::array<double, 3> v{};
  for (int a = 0; a < 3; ++a) {
    double lag = 0;  // Σ Δv_j (t_k - midpoint of interval j) over the window's intervals
    for (int m = 0; m < window_; ++m) {
      const int j = (k + kMaxWindow - m) % kMaxWindow, jp = (j + kMaxWindow - 1) % kMaxWindow;
      lag += dv_[j][a] * (t_[k] - 0.5 * (t_[j] + t_[jp]));
    }
    v[a] = (y_[k][a] - y_[old][a] + lag) / span;
  }
  x_ = {theta, alpha, beta, v[0], v[1], v[2]};
  return x_;
}

}  // namespace rdip::estimation
