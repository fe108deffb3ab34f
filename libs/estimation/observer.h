// A model-based state observer for the encoder path: the rates the bridge publishes by default
// (hardware_bridge --rate-estimator observer) instead of the windowed backward difference
// (rig::RateEstimator, --rate-estimator difference). Its angle estimate is filtered too; the bridge and the environment publish the
// encoders' angles beside its rates.
//
// Each encoder sample k at interval dt: predict with Eq. (6) under the arm acceleration applied
// over the interval (RK4, sub-steps of at most 1 ms, §3.1), then correct each axis by its angle
// innovation e = y - x̂⁻ (Luenberger form, one gain pair per axis):
//   angle += l1 e,   rate += (l2 / dt) e,   l1 = 1 - p², l2 = (1 - p)², p = exp(-ω dt),
// which places both eigenvalues of an axis's error dynamics (a double integrator sampled at dt)
// at p: critically damped at `bandwidth` ω rad/s (a rate error e0 decays as e0 (1 + ωt) e^(-ωt)).
// With the model exact, the error left is the encoders' quantisation, filtered at ω; a model
// error a (rad/s²) biases the rate by about 2a/ω and the angle by a/ω². The backward difference
// over w samples has no model bias but lags by ~w/2 samples: ~5 ms at the bridge's default
// w = 10, a rate error of 1.5 rad/s at 300 rad/s², common in a swing. On a 4 s chirp-driven
// swing through the rig's encoders (estimation_test.cpp) the rates' RMS error is 0.013 rad/s at
// ω = 200 against the difference's 0.58, and 0.078 against 0.56 with the plant's masses and
// moments 10 % off and l2 10 % short (0.10 at ω = 150, 0.056 at 300, 0.14 at 100; the
// compensated difference, compensated_difference.h: 0.041 and 0.059).
//
// A pure value type (no allocation, no I/O), shared by the bridge and the environment's
// deployed path (env::Encoders::rates), so training, evaluation and the rig see the same
// estimate.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "model/dynamics.h"
#include "model/params.h"

namespace rdip::estimation {

// Quiet holds (issue 26): the rates' quantisation noise, filtered at ω, goes through the catch's
// large upright gains (at EP3 the LQR's alpha', beta' gains are 42 and 77 rad/s^2 per rad/s), and
// at 200 rad/s it made u's standard deviation at rest 2.2 (EP1) and 4.3 (EP3) rad/s^2. A slower
// observer is quieter but sees a kick late, and leans on a wrong model more. So the bandwidth
// follows the innovation: while the model predicts every axis's angle to within fast_counts of
// the middle of its encoder's count (2: 1.5 counts outside the count the encoder reports), the
// observer runs at rest_bandwidth; an innovation beyond that on any axis (a kick, a swing the
// model does not foresee, a wrong start) puts all axes at `bandwidth` from that sample on, for
// fast_hold after the last such sample. rest_bandwidth = 0 (or >= bandwidth) keeps the bandwidth
// fixed, as before. With dead_zone the count's own width adds no noise either. Rest is also the
// arm's: while the estimate's arm rate exceeds rest_arm_speed the observer stays at `bandwidth`.
// Without that, on plants 10 % off the model the slow observer let the catch's slow arm mode
// swing (EP3 held in 0.78 of 150 such plants against 0.90 at 200 rad/s; 0.91 with it,
// tests/hold_quiet_test.cpp). 0.4 rad/s, not lower: after a transition into EP3 the catch brings
// the arm back at 0.1-0.36 rad/s, and at 0.2 that made EP3's hold chatter in the demo. Measured
// in the 60 s demo (scenarios/README.md, "Quiet holds").
struct ObserverConfig {
  static constexpr double kMaxBandwidth = 2000.0;  // [rad/s]; bandwidth in (0, kMaxBandwidth]
  double bandwidth = 200.0;  // ω [rad/s] of each axis's critically damped error decay
  double max_step = 1e-3;    // prediction sub-step [s] (the physics step)
  double rest_bandwidth = 50.0;  // [rad/s] while the innovations are small; 0: always `bandwidth`
  double fast_counts = 2.0;      // innovation [encoder counts] beyond which the observer runs at `bandwidth`
  double fast_hold = 0.1;        // [s] at `bandwidth` after the last such innovation
  double rest_arm_speed = 0.4;   // [rad/s] the arm's estimated rate beyond which it is not at rest; 0: no such test
  // The innovation's dead zone [counts] about the middle of the sample's count (the encoders
  // floor: the angle lies in [y, y + resolution)): 0.5 corrects nothing while the prediction lies
  // in the count the encoder reports, only by how far it lies outside; 0: e = y - x̂, as before.
  double dead_zone = 0.5;
  // Each encoder's resolution [rad per count] (theta, alpha, beta): the rig's (rig::EncoderSpec)
  // unless the caller's encoders differ; 0: an exact axis (no dead zone, never "surprised").
  std::array<double, 3> resolution = {6.283185307179586 / 20000, 6.283185307179586 / 8192, 6.283185307179586 / 4096};
  bool adaptive() const { return rest_bandwidth > 0 && rest_bandwidth < bandwidth; }
  std::vector<std::string> validate() const;
};

// What the adaptive observer did, sample by sample (what a bridge reports at its exit): the
// samples corrected, those at `bandwidth`, and the samples that set it fast by an angle's
// innovation beyond fast_counts or (else) by the arm's rate beyond rest_arm_speed.
struct ObserverCounts {
  std::uint64_t samples = 0, fast = 0, by_angle = 0, by_arm = 0;
};

class StateObserver {
 public:
  // h: the model the prediction uses (Table 2, or identified parameters).
  StateObserver(const model::Coefficients& h, const ObserverConfig& config);
  // Starts from x (e.g. the first sample's angles at rest), at `bandwidth` for fast_hold (a
  // start's rates are a guess); fast_left [s]: a snapshot's (fast_left()).
  void reset(const model::State& x) { reset(x, config_.fast_hold); }
  void reset(const model::State& x, double fast_left) { x_ = x, fast_left_ = fast_left; }
  // One encoder sample: u [rad/s²] was applied over the last dt [s]; y are the measured angles.
  // dt <= 0 (a repeated timestamp) corrects nothing and returns the estimate as it was.
  const model::State& update(double dt, double u, double theta, double alpha, double beta);
  // update() in two halves, for a caller that predicts many observers at once (the environment:
  // model::rk4_steps over its instances): predict() is update()'s prediction of the state after
  // dt (of state(), in sub-steps of at most max_step); correct() takes that prediction and the
  // sample. predict then correct is update, to the SIMD kernel's rounding.
  model::State predict(double dt, double u) const;
  const model::State& correct(double dt, const model::State& predicted, double theta, double alpha, double beta);
  int substeps(double dt) const;  // the prediction's sub-steps over dt
  const model::State& state() const { return x_; }
  const ObserverConfig& config() const { return config_; }
  // Time left at `bandwidth` [s] (adaptive(): 0 at rest_bandwidth); what a snapshot keeps beside state().
  double fast_left() const { return fast_left_; }
  bool fast() const { return !config_.adaptive() || fast_left_ > 0; }
  const ObserverCounts& counts() const { return counts_; }

 private:
  model::Coefficients h_;
  ObserverConfig config_;
  model::State x_{};
  double fast_left_ = 0;
  ObserverCounts counts_;
  double gain_dt_ = -1, l1_ = 0, l2_ = 0, rest_l1_ = 0, rest_l2_ = 0;  // the gains of the last dt
  std::array<double, 3> fast_innovation_{};  // fast_counts * resolution [rad]
  std::array<double, 3> dead_zone_{};        // dead_zone * resolution [rad]
};

}  // namespace rdip::estimation
