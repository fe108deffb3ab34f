// The deployed sensing path on a command line (rdip evaluate, rdip-lab demos, rdip-lab finetune): the
// rig's quantised encoders with the bridge's rate estimate (--rates: the observer, the default
// as in the bridge, or the backward difference, compensated or not), and the controller's
// latency within the agent step (env::EnvOptions::encoders, latency_steps; docs/environment.md).
// One spelling and one check.
#pragma once

#include <CLI/CLI.hpp>
#include <cmath>
#include <string>

#include "core/format.h"
#include "core/result.h"
#include "env/options.h"
#include "estimation/observer.h"

namespace rdip::cli {

struct DeployedPathArgs {
  bool encoders = false;
  std::string rates;  // empty: the bridge's default (env::rig_encoders().rates, the observer)
  double observer_bandwidth = env::Encoders{}.observer_bandwidth;
  bool observer_bandwidth_given = false;  // on the command line, even at its default
  double observer_rest_bandwidth = env::Encoders{}.observer_rest_bandwidth;
  double observer_dead_zone = env::Encoders{}.observer_dead_zone;
  double observer_fast_counts = env::Encoders{}.observer_fast_counts;
  double observer_fast_hold = env::Encoders{}.observer_fast_hold;
  double observer_rest_arm_speed = env::Encoders{}.observer_rest_arm_speed;
  bool observer_rest_given = false;  // any of the observer's rest options
  int latency_ms = 0;
};

inline void add_deployed_path_options(CLI::App& app, DeployedPathArgs& a) {
  app.add_flag("--encoders", a.encoders,
               "Observe through the rig's encoders (20000/8192/4096 counts, rates by the bridge's estimator)");
  app.add_option("--rates", a.rates,
                 "With --encoders: the bridge's rate estimate (its --rate-estimator): observer (model-based; the "
                 "default, as the bridge's), difference (windowed backward difference) or compensated (the "
                 "difference's lag removed by the model)");
  app.add_option("--observer-bandwidth", a.observer_bandwidth,
                 "With --encoders and the observer (the default --rates): its bandwidth [rad/s]")
      ->capture_default_str()
      ->each([&a](const std::string&) { a.observer_bandwidth_given = true; });
  app.add_option("--observer-rest-bandwidth", a.observer_rest_bandwidth,
                 "With --encoders and the observer: its bandwidth while its innovations stay within --observer-fast-counts "
                 "(quiet holds; the bridge's); 0: always --observer-bandwidth [rad/s]")
      ->capture_default_str()
      ->each([&a](const std::string&) { a.observer_rest_given = true; });
  app.add_option("--observer-dead-zone", a.observer_dead_zone,
                 "With --encoders and the observer: its innovation dead zone about the middle of the count (the "
                 "bridge's) [counts]; 0: none")
      ->capture_default_str()
      ->each([&a](const std::string&) { a.observer_rest_given = true; });
  app.add_option("--observer-fast-counts", a.observer_fast_counts,
                 "With --encoders and the observer: an innovation beyond this many counts on any axis puts it at "
                 "--observer-bandwidth (the bridge's) [counts]")
      ->capture_default_str()
      ->each([&a](const std::string&) { a.observer_rest_given = true; });
  app.add_option("--observer-fast-hold", a.observer_fast_hold,
                 "With --encoders and the observer: how long it stays at --observer-bandwidth after such an "
                 "innovation (the bridge's) [s]")
      ->capture_default_str()
      ->each([&a](const std::string&) { a.observer_rest_given = true; });
  app.add_option("--observer-rest-arm-speed", a.observer_rest_arm_speed,
                 "With --encoders and the observer: the arm's estimated rate beyond which it is not at rest and "
                 "runs at --observer-bandwidth (the bridge's) [rad/s]; 0: no such test")
      ->capture_default_str()
      ->each([&a](const std::string&) { a.observer_rest_given = true; });
  app.add_option("--latency-ms", a.latency_ms, "The new action takes effect this many ms into each 10 ms step")
      ->capture_default_str();
}

// Sets e.encoders and e.latency_steps; the error names the flag.
inline Status apply_deployed_path(const DeployedPathArgs& a, env::EnvOptions& e) {
  const int period_ms = static_cast<int>(std::llround(e.substeps * e.dt * 1e3));
  if (a.latency_ms < 0 || a.latency_ms >= period_ms)
    return Error{"--latency-ms must be in [0, " + std::to_string(period_ms - 1) + "] (within the " +
                 std::to_string(period_ms) + " ms agent step), got " + std::to_string(a.latency_ms)};
  if (!a.rates.empty() && !a.encoders)
    return Error{"--rates " + a.rates + " needs --encoders (it estimates the encoders' rates)"};
  const bool bandwidth_given = a.observer_bandwidth_given;
  e.latency_steps = env::latency_steps_for(a.latency_ms, e.dt);
  if (!a.encoders) {
    if (bandwidth_given) return Error{"--observer-bandwidth takes effect only with --encoders (and the observer)"};
    if (a.observer_rest_given)
      return Error{"the observer's --observer-rest-bandwidth, -dead-zone, -fast-counts, -fast-hold and -rest-arm-speed take effect only with --encoders (and the observer)"};
    return Status::Ok();
  }
  e.encoders = env::rig_encoders();  // with the bridge's default rate estimate
  if (!a.rates.empty()) {
    const auto rates = env::parse_rate_estimate(a.rates);
    if (!rates) return Error{"--rates: " + rates.message()};
    e.encoders.rates = *rates;
  }
  if (bandwidth_given && e.encoders.rates != env::RateEstimate::kObserver)
    return Error{"--observer-bandwidth takes effect only with the observer, not --rates " + a.rates};
  if (a.observer_rest_given && e.encoders.rates != env::RateEstimate::kObserver)
    return Error{"the observer's --observer-rest-bandwidth, -dead-zone, -fast-counts, -fast-hold and -rest-arm-speed take effect only with the observer, not --rates " +
                 a.rates};
  e.encoders.observer_bandwidth = a.observer_bandwidth;
  e.encoders.observer_rest_bandwidth = a.observer_rest_bandwidth;
  e.encoders.observer_dead_zone = a.observer_dead_zone;
  e.encoders.observer_fast_counts = a.observer_fast_counts;
  e.encoders.observer_fast_hold = a.observer_fast_hold;
  e.encoders.observer_rest_arm_speed = a.observer_rest_arm_speed;
  constexpr double kMax = estimation::ObserverConfig::kMaxBandwidth;
  if (e.encoders.rates == env::RateEstimate::kObserver && !(a.observer_bandwidth > 0 && a.observer_bandwidth <= kMax))
    return Error{"--observer-bandwidth must be in (0, " + format_number(kMax) + "] rad/s, got " +
                 format_number(a.observer_bandwidth)};
  if (e.encoders.rates == env::RateEstimate::kObserver)
    if (const auto p = env::observer_config(e.encoders).validate(); !p.empty())
      return Error{"--observer-rest-bandwidth/-dead-zone/-fast-counts/-fast-hold/-rest-arm-speed: " + p.front()};
  return Status::Ok();
}

}  // namespace rdip::cli
