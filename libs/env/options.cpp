#include "env/options.h"

#include <cmath>
#include <utility>

#include "core/format.h"
#include "estimation/observer.h"

namespace rdip::env {

const char* rate_estimate_name(RateEstimate r) {
  switch (r) {
    case RateEstimate::kDifference: return "difference";
    case RateEstimate::kCompensated: return "compensated";
    case RateEstimate::kObserver: return "observer";
  }
  return "?";
}

Result<RateEstimate> parse_rate_estimate(const std::string& name) {
  for (RateEstimate r : {RateEstimate::kDifference, RateEstimate::kCompensated, RateEstimate::kObserver})
    if (name == rate_estimate_name(r)) return r;
  return Error{"unknown rate estimate \"" + name + "\" (difference, compensated or observer)"};
}

estimation::ObserverConfig observer_config(const Encoders& e) {
  estimation::ObserverConfig c = e.observer;
  const int counts[3] = {e.counts_theta, e.counts_alpha, e.counts_beta};
  for (int i = 0; i < 3; ++i) c.resolution[i] = counts[i] > 0 ? kTwoPi / counts[i] : 0.0;
  return c;
}

std::vector<std::string> EnvOptions::validate() const {
  std::vector<std::string> p = model::validate(params);
  auto positive = [&](const char* name, double v) {
    if (!(v > 0) || !std::isfinite(v)) p.push_back(std::string(name) + " must be > 0, got " + format_number(v));
  };
  auto non_negative = [&](const char* name, double v) {
    if (!(v >= 0) || !std::isfinite(v)) p.push_back(std::string(name) + " must be >= 0, got " + format_number(v));
  };
  positive("dt", dt);
  if (substeps < 1) p.push_back("substeps must be >= 1, got " + std::to_string(substeps));
  if (episode_steps < 1) p.push_back("episode_steps must be >= 1, got " + std::to_string(episode_steps));
  positive("u_max", u_max);
  positive("rate_scale", rate_scale);
  non_negative("start.theta", start.theta);
  non_negative("start.alpha", start.alpha);
  non_negative("start.beta", start.beta);
  non_negative("start.dtheta", start.dtheta);
  non_negative("start.dalpha", start.dalpha);
  non_negative("start.dbeta", start.dbeta);
  non_negative("start.near_angle", start.near_angle);
  non_negative("start.near_rate", start.near_rate);
  if (!(start.at_equilibrium >= 0 && start.at_equilibrium <= 1))
    p.push_back("start.at_equilibrium must be in [0, 1], got " + format_number(start.at_equilibrium));
  non_negative("start.target_angle", start.target_angle);
  non_negative("start.target_rate", start.target_rate);
  if (!(start.at_target >= 0 && start.at_target <= 1))
    p.push_back("start.at_target must be in [0, 1], got " + format_number(start.at_target));
  else if (start.at_equilibrium >= 0 && start.at_target + start.at_equilibrium > 1)
    p.push_back("start.at_target + start.at_equilibrium must be at most 1, got " +
                format_number(start.at_target + start.at_equilibrium));
  non_negative("limits.max_arm_speed", limits.max_arm_speed);
  non_negative("limits.max_arm_angle", limits.max_arm_angle);
  non_negative("limits.max_pendulum_speed", limits.max_pendulum_speed);
  if (!std::isfinite(termination_reward)) p.push_back("termination_reward must be finite");
  for (auto [name, counts] : {std::pair{"encoders.counts_theta", encoders.counts_theta},
                               {"encoders.counts_alpha", encoders.counts_alpha},
                               {"encoders.counts_beta", encoders.counts_beta}})
    if (counts < 0) p.push_back(std::string(name) + " must be >= 0 (0: exact), got " + std::to_string(counts));
  if (encoders.rate_window < 1 || encoders.rate_window >= rig::RateEstimator::kMaxWindow)
    p.push_back("encoders.rate_window must be in [1, " + std::to_string(rig::RateEstimator::kMaxWindow - 1) +
                "], got " + std::to_string(encoders.rate_window));
  if (encoders.rates != RateEstimate::kDifference && !encoders.on())
    p.push_back(std::string("encoders.rates = ") + rate_estimate_name(encoders.rates) +
                " needs encoder counts (encoders.counts_theta, counts_alpha or counts_beta > 0)");
  if (encoders.rates == RateEstimate::kObserver)
    for (const std::string& q : observer_config(encoders).validate())
      p.push_back("encoders." + q);
  if (latency_steps < 0 || (substeps >= 1 && latency_steps >= substeps))
    p.push_back("latency_steps must be in [0, substeps - 1 = " + std::to_string(substeps - 1) + "], got " +
                std::to_string(latency_steps));
  if (!(param_spread >= 0 && param_spread < 1))
    p.push_back("param_spread must be in [0, 1), got " + format_number(param_spread));
  for (std::size_t k = 0; k < field_spread.size(); ++k)
    if (!(field_spread[k] >= 0 && field_spread[k] < 1))
      p.push_back("field_spread of " + std::string(model::param_fields()[k].name) + " must be in [0, 1), got " +
                  format_number(field_spread[k]));
  if (fixed_target < -1 || fixed_target > 3)
    p.push_back("fixed_target must be -1 (random) or 0..3, got " + std::to_string(fixed_target));
  return p;
}

}  // namespace rdip::env
