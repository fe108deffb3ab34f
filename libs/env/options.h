// Options of the paper's training environment (§3.1, §3.3). Defaults reproduce the paper where
// it is specific; where it leaves a choice open (ERRATA.md) the choice is an option with the
// printed form available, and the default is documented beside it.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "core/constants.h"
#include "estimation/observer.h"
#include "model/params.h"
#include "policy/observation.h"
#include "rig_protocol/encoders.h"

namespace rdip::env {

// Eq. (16) as printed (R_beta_dot twice, no R_beta, no R_theta_dot) or as intended (ERRATA.md).
enum class RewardForm { kCorrected, kPrinted };

// Initial states of Eq. (15): each coordinate uniform on [-range, range].
struct StartDistribution {
  double theta = kPi;
  double alpha = kPi;
  double beta = kPi;
  double dtheta = 7.0;
  double dalpha = 10.0;
  double dbeta = 20.0;
  // Beyond Eq. (15): this fraction of episodes instead starts at rest near a uniformly random
  // equilibrium (each angle within +-near_angle of it, each rate within +-near_rate), the starts
  // of issue 7's transition matrix, which Eq. (15)'s uniform draw almost never produces (a start
  // within 0.3 rad of EP3 with small rates is ~1e-4 of its draws). 0: the paper's starts only.
  double at_equilibrium = 0.0;
  double near_angle = 0.05;  // [rad]
  double near_rate = 0.05;   // [rad/s]
  // Also beyond Eq. (15): this fraction of episodes starts near the episode's own target (a
  // hold), each angle within +-target_angle of it and each rate within +-target_rate. Holding the
  // unstable equilibria is what the value of every transition into them rests on, and a random
  // start lands at its own target only a quarter of the time. Drawn before at_equilibrium; the
  // two fractions together are at most 1. 0: off.
  double at_target = 0.0;
  double target_angle = 0.2;  // [rad]
  double target_rate = 0.5;   // [rad/s]
};

// Physical limits whose violation terminates the episode (the paper says only that violations
// end it). A limit of 0 is disabled. The default arm-speed limit stands for the rig's protection,
// which stops control when the arm exceeds its speed limit (§4.2): 25 rad/s (about 240 rpm, an
// 80 W BLDC through a 16:1 reduction). Pendulum rates have no hardware limit; 100 rad/s only
// catches runaway integration long before it turns into Inf.
struct Limits {
  double max_arm_speed = 25.0;        // |theta'| [rad/s]
  double max_arm_angle = 0.0;         // |theta| [rad] (unwrapped; 0: the arm turns freely)
  double max_pendulum_speed = 100.0;  // |alpha'|, |beta'| [rad/s]
};

// The deployed sensing path (paper §2; the hardware bridge, docs/realtime.md): the observation is
// built from what the rig's encoders report, sampled every physics step (1 ms), instead of the
// exact state. Each angle is the count an ideal encoder gives at it, converted back to radians
// (rig::angle_to_counts, rig::counts_to_angle); each rate is the bridge's estimate (`rates`; with
// kDifference its windowed backward difference of those angles, rig::RateEstimator over the last
// rate_window samples). At an episode's start the difference holds the rate_window samples the
// start state would have given moving at its own rates (so a start's rates are seen, quantised,
// as on a running rig). A count of 0 keeps that axis (angle and rate) exact. A model-based
// estimate (`rates`) starts from that primed reading and runs on every sample after it. The
// reward, the limits and the success rules of evaluation stay on the true state.
enum class RateEstimate { kDifference = 0, kCompensated = 1, kObserver = 2 };
const char* rate_estimate_name(RateEstimate r);  // "difference", "compensated", "observer"
// The inverse of rate_estimate_name; the error names the choices.
Result<RateEstimate> parse_rate_estimate(const std::string& name);

struct Encoders {
  int counts_theta = 0;  // counts per revolution of the arm's encoder; the rig's: 20000
  int counts_alpha = 0;  // pendulum 1; the rig's: 8192
  int counts_beta = 0;   // pendulum 2; the rig's: 4096
  int rate_window = 10;  // samples in the rate difference (the bridge's --rate-window default)
  // How the rates are estimated (the bridge's --rate-estimator): kDifference, the windowed
  // backward difference; kCompensated, the same with its lag removed by the model
  // (estimation/compensated_difference.h); kObserver, the model-based observer
  // (estimation/observer.h). The model ones predict on `params` (the nominal model, not an
  // episode's param_spread draw) under the applied u; the angles stay the encoders' (as the
  // bridge publishes them). Needs encoder counts (on()): off, the field is kDifference; the
  // rig's encoders (rig_encoders) come with the bridge's default, the observer.
  RateEstimate rates = RateEstimate::kDifference;
  // The observer's settings (the bridge's --observer-* options, estimation/observer.h), for
  // rates = kObserver; its resolution is the counts' (observer_config).
  estimation::ObserverConfig observer;
  bool on() const { return counts_theta > 0 || counts_alpha > 0 || counts_beta > 0; }
};
// The observer these encoders' rates come from (with their resolutions; an exact axis, 0 counts,
// has none), as the bridge builds its own (hardware_bridge/config.h).
estimation::ObserverConfig observer_config(const Encoders& e);
// The rig's encoders (paper §2), with the bridge's default rate estimate (the observer, at its
// default bandwidth) and rate window.
inline Encoders rig_encoders() {
  const rig::EncoderSpec spec;
  Encoders e;
  e.counts_theta = spec.counts_theta, e.counts_alpha = spec.counts_alpha, e.counts_beta = spec.counts_beta;
  e.rates = RateEstimate::kObserver;
  return e;
}

struct EnvOptions {
  model::Params params;
  double dt = 1e-3;           // physics step (RK4), §3.1
  int substeps = 10;          // physics steps per agent step: the agent acts every 10 ms
  int episode_steps = 1000;   // 10 s episodes; reaching it truncates (not terminal)
  double u_max = 50.0;        // action [-1, 1] scales to u in [-u_max, u_max] rad/s^2
  policy::EpEncoding ep_encoding = policy::EpEncoding::kScalar;
  RewardForm reward = RewardForm::kCorrected;
  StartDistribution start;
  Limits limits;
  double termination_reward = 0.0;  // reward of the step that violates a limit (a penalty if < 0)
  double rate_scale = 1.0;          // observation carries rates times this (1: as printed)
  int fixed_target = -1;            // -1: a uniformly random EP every episode; 0..3: always that
  std::uint64_t seed = 0;           // instance k of a batch draws from Rng(seed + k)
  // The deployed path and domain randomisation (docs/environment.md); all off by default, and
  // off they change nothing (no draw, no extra work).
  Encoders encoders;                // quantised encoders and estimated rates in the observation
  int latency_steps = 0;            // the new action takes effect this many physics steps into
                                    // the agent step; the previous one is held until then
                                    // (a controller's 1-2 ms of delay: 1 or 2 at dt = 1 ms)
  double param_spread = 0.0;        // s: every episode, each physical parameter of `params`
                                    // (all but g) times its own U(1 - s, 1 + s) from the
                                    // instance's Rng; 0.1 is +-10 %
  // Each parameter's own spread where it is wider than param_spread (model::param_fields order;
  // g's is unused): parameter k times U(1 - s_k, 1 + s_k), s_k = max(param_spread,
  // field_spread[k]). All 0: param_spread alone. rdip make-policy widens it where rdip
  // identify's report says a parameter is not determined (recipe/spread.h).
  std::array<double, 19> field_spread{};
  bool reference_kernel = false;    // std::sin RK4 instead of the SIMD kernel (for tests)

  // Whether episodes draw their own parameters (param_spread or field_spread above 0).
  bool spreads() const {
    for (double s : field_spread)
      if (s > 0) return true;
    return param_spread > 0;
  }

  // Every problem, naming the field and the allowed range; empty when valid.
  std::vector<std::string> validate() const;
};

// A latency in milliseconds as EnvOptions::latency_steps: whole physics steps of dt seconds.
inline int latency_steps_for(double ms, double dt) { return static_cast<int>(std::llround(ms * 1e-3 / dt)); }

}  // namespace rdip::env
