// The robustness sweep: the matrix and recovery (no mean reward) under each deployed-path
// condition — parameters +-10 %, the rig's encoders, 1 and 2 ms of latency, all combined.
#include "eval/evaluator.h"
#include "eval/rollout.h"

namespace rdip::eval {

std::vector<Condition> robustness_conditions(const env::EnvOptions& e) {
  const int one_ms = env::latency_steps_for(1.0, e.dt);
  Condition nominal{"nominal", "nominal", {}, 0, 0.0};
  Condition params = nominal, encoders = nominal, lat1 = nominal, lat2 = nominal, all = nominal;
  params.name = "params10", params.label = "params +-10 %", params.param_spread = 0.1;
  encoders.name = "encoders", encoders.label = "encoders", encoders.encoders = env::rig_encoders();
  lat1.name = "latency1ms", lat1.label = "latency 1 ms", lat1.latency_steps = one_ms;
  lat2.name = "latency2ms", lat2.label = "latency 2 ms", lat2.latency_steps = 2 * one_ms;
  all.name = "combined", all.label = "combined (+-10 %, encoders, 2 ms)", all.param_spread = 0.1;
  all.encoders = env::rig_encoders(), all.latency_steps = 2 * one_ms;
  return {nominal, params, encoders, lat1, lat2, all};
}

Result<std::vector<ConditionReport>> evaluate_robustness(policy::Policy& policy, const EvalOptions& options,
                                                         const std::vector<Condition>& conditions) {
  std::vector<ConditionReport> out;
  for (const Condition& c : conditions) {
    EvalOptions o = options;
    o.env.encoders = c.encoders;
    o.env.latency_steps = c.latency_steps;
    o.env.param_spread = c.param_spread;
    auto r = detail::run_evaluation(policy, o, false);
    if (!r) return Error{c.name + ": " + r.message()};
    out.push_back({c, *r});
  }
  return out;
}

}  // namespace rdip::eval
