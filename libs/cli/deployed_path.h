// The deployed sensing path on a command line (rdip evaluate, rdip-lab demos, rdip-lab finetune): the
// rig's quantised encoders with the bridge's rate estimate (--rates: the observer, the default
// as in the bridge, or the backward difference, compensated or not), and the controller's
// latency within the agent step (env::EnvOptions::encoders, latency_steps; docs/environment.md).
// One spelling and one check.
#pragma once

#include <CLI/CLI.hpp>
#include <cmath>
#include <string>

#include "core/result.h"
#include "env/options.h"
#include "estimation/observer.h"
#include "observer_options.h"

namespace rdip::cli {

struct DeployedPathArgs {
  bool encoders = false;
  std::string rates;  // empty: the bridge's default (env::rig_encoders().rates, the observer)
  estimation::ObserverConfig observer = env::Encoders{}.observer;  // the bridge's --observer-* (observer_options.h)
  ObserverFlags observer_flags;
  int latency_ms = 0;
};

inline void add_deployed_path_options(CLI::App& app, DeployedPathArgs& a) {
  app.add_flag("--encoders", a.encoders,
               "Observe through the rig's encoders (20000/8192/4096 counts, rates by the bridge's estimator)");
  app.add_option("--rates", a.rates,
                 "With --encoders: the bridge's rate estimate (its --rate-estimator): observer (model-based; the "
                 "default, as the bridge's), difference (windowed backward difference) or compensated (the "
                 "difference's lag removed by the model)");
  add_observer_options(app, a.observer, a.observer_flags, "With --encoders and the observer (the default --rates): ");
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
  const std::string& given = a.observer_flags.given;  // an --observer-* option
  e.latency_steps = env::latency_steps_for(a.latency_ms, e.dt);
  if (!a.encoders) {
    if (!given.empty()) return Error{given + " takes effect only with --encoders (and the observer)"};
    return Status::Ok();
  }
  e.encoders = env::rig_encoders();  // with the bridge's default rate estimate
  if (!a.rates.empty()) {
    const auto rates = env::parse_rate_estimate(a.rates);
    if (!rates) return Error{"--rates: " + rates.message()};
    e.encoders.rates = *rates;
  }
  if (!given.empty() && e.encoders.rates != env::RateEstimate::kObserver)
    return Error{given + " takes effect only with the observer, not --rates " + a.rates};
  e.encoders.observer = a.observer;  // each option's range is checked as it is parsed
  return Status::Ok();
}

}  // namespace rdip::cli
