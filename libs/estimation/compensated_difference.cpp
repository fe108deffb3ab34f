#include "estimation/compensated_difference.h"

#include <algorithm>

#include "model/fast_trig.h"

namespace rdip::estimation {

CompensatedDifference::CompensatedDifference(const model::Coefficients& h, int window)
    : h_(h), window_(std::clamp(window, 1, kMaxWindow - 1)) {}

void CompensatedDifference::reset(const model::State& x) {
  m_.x = x;
  m_.head = 1, m_.filled = 1;
  m_.t[0] = 0.0;
  m_.y[0] = {x.theta, x.alpha, x.beta};
  m_.dv[0] = {0.0, 0.0, 0.0};
}

const model::State& CompensatedDifference::update(double dt, double u, double theta, double alpha, double beta) {
  if (!(dt > 0)) return m_.x;
  return update(dt, u, model::rk4_step<double, model::FastTrig>(h_, m_.x, u, dt), theta, alpha, beta);  // as the observer's
}

const model::State& CompensatedDifference::update(double dt, double u, const model::State& p, double theta,
                                                  double alpha, double beta) {
  Memory& m = m_;
  if (!(dt > 0)) return m.x;
  const int k = m.head;
  const int prev = (k + kMaxWindow - 1) % kMaxWindow;
  m.t[k] = m.t[prev] + dt;
  m.y[k] = {theta, alpha, beta};
  m.dv[k] = {u * dt, p.dalpha - m.x.dalpha, p.dbeta - m.x.dbeta};
  m.head = (k + 1) % kMaxWindow;
  m.filled = std::min(m.filled + 1, kMaxWindow);
  if (m.filled <= window_) {  // the window is not full yet: the model's prediction
    m.x = p;
    m.x.theta = theta, m.x.alpha = alpha, m.x.beta = beta;
    return m.x;
  }
  const int old = (k + kMaxWindow - window_) % kMaxWindow;
  const double span = m.t[k] - m.t[old];
  std::array<double, 3> v{};
  for (int a = 0; a < 3; ++a) {
    double lag = 0;  // Σ Δv_j (midpoint of interval j - t_{k-w}) over the window's intervals
    for (int i = 0; i < window_; ++i) {
      const int j = (k + kMaxWindow - i) % kMaxWindow, jp = (j + kMaxWindow - 1) % kMaxWindow;
      lag += m.dv[j][a] * (0.5 * (m.t[j] + m.t[jp]) - m.t[old]);
    }
    v[a] = (m.y[k][a] - m.y[old][a] + lag) / span;
  }
  m.x = {theta, alpha, beta, v[0], v[1], v[2]};
  return m.x;
}

}  // namespace rdip::estimation
