// The bridge's windowed backward difference with its lag removed by the model (the encoder
// path's "compensated" rate estimate).
//
// Over a window of w samples the difference of the angles is the integral of the rate, and
// v(t) = v_k - ∫_t^{t_k} a, so
//   y_k - y_{k-w} = (t_k - t_{k-w}) v_k - ∫ (t - t_{k-w}) a(t) dt   (over the window),
// and the plain difference (rig::RateEstimator) gives the rate about w/2 samples late. Here the
// integral is restored from the model: over each sample interval j the velocity change Δv_j of
// one RK4 step of Eq. (6) from the last estimate under the applied input, placed at the
// interval's midpoint:
//   v_k = [y_k - y_{k-w} + Σ_j Δv_j ((t_{j-1} + t_j) / 2 - t_{k-w})] / (t_k - t_{k-w}).
// An acceleration held over each sample (the arm's: u) is compensated exactly, a smooth one to
// the midpoint rule's error (Σ gives a (t_k - t_{k-w})² / 2 for a constant a); a model error
// a_err (rad/s²) biases the rate by only about a_err (t_k - t_{k-w}) / 2 (0.15 rad/s for
// 30 rad/s² over 10 ms). Quantisation noise is the difference's. A rate step the model does not
// know (a kick) is seen in full after w samples, as with the difference; the observer
// (observer.h) filters quantisation more but sees a kick later. The arm's Δv is u Δt exactly.
// Angles are the encoders'. Until w samples are in after reset(), the rates are the model's
// prediction from the reset state.
#pragma once

#include <array>

#include "model/dynamics.h"
#include "model/params.h"

namespace rdip::estimation {

class CompensatedDifference {
 public:
  static constexpr int kMaxWindow = 64;
  // h: the model (Table 2, or identified parameters); window in [1, kMaxWindow - 1].
  CompensatedDifference(const model::Coefficients& h, int window);
  void reset(const model::State& x);
  // One encoder sample: u [rad/s²] was applied over the last dt [s]; y are the measured angles.
  // dt <= 0 (a repeated timestamp) changes nothing.
  const model::State& update(double dt, double u, double theta, double alpha, double beta);
  // update() given its one RK4 step of Eq. (6) from state() under u over dt (`predicted`), for a
  // caller that predicts many at once (the environment, model::rk4_steps).
  const model::State& update(double dt, double u, const model::State& predicted, double theta, double alpha,
                             double beta);
  const model::State& state() const { return m_.x; }
  int window() const { return window_; }

  // What it remembers (plain data: a snapshot restores it exactly; the model and the window are
  // the constructor's).
  struct Memory {
    model::State x{};
    int head = 0, filled = 0;  // the newest sample is at head - 1; filled samples are held
    std::array<double, kMaxWindow> t{};
    std::array<std::array<double, 3>, kMaxWindow> y{}, dv{};  // angles; Δv of the interval ending here
  };
  const Memory& memory() const { return m_; }
  void restore(const Memory& m) { m_ = m; }

 private:
  model::Coefficients h_;
  int window_;
  Memory m_;
};

}  // namespace rdip::estimation
