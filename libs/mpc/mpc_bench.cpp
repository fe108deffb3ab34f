// The cost of planning at run time (mpc/planned_controller.h): one control step of the policy
// refined by a fresh MPPI plan, samples x horizon agent steps of the model and of the policy.
// It must fit the controller's 10 ms agent period to run on the rig.
#include <benchmark/benchmark.h>

#include "mpc/planned_controller.h"
#include "tqc/agent.h"
#include "tqc/export.h"

namespace {

using namespace rdip;

// A policy of the shipped one's shape (13 -> 256 -> 256 -> 1, one-hot EP, rates x 0.1); the
// cost does not depend on its weights.
policy::Policy shipped_shape() {
  tqc::TqcOptions o;
  o.obs_size = 13;
  o.actor_hidden = {256, 256};
  o.critic_hidden = {8};
  o.batch_size = 4;
  policy::PolicyInfo info;
  info.ep_encoding = policy::EpEncoding::kOneHot;
  info.rate_scale = 0.1f;
  return tqc::export_policy(std::move(tqc::Agent::create(o)).value(), info);
}

// Args: samples, horizon (agent steps).
void BM_PlannedControlStep(benchmark::State& state) {
  const policy::Policy policy = shipped_shape();
  mpc::MppiOptions m;
  m.samples = static_cast<int>(state.range(0));
  m.horizon = static_cast<int>(state.range(1));
  m.sigma = 0.3;
  auto pc = mpc::PlannedController::create(policy, env::EnvOptions{}, m, nullptr);
  if (!pc) {
    state.SkipWithError(pc.message().c_str());
    return;
  }
  model::State x = model::equilibrium_state(model::Equilibrium::kDownDown);
  x.alpha += 0.5, x.dbeta = 3.0;
  std::uint64_t seed = 0;
  for (auto _ : state) benchmark::DoNotOptimize(pc->act(x, model::Equilibrium::kUpUp, 0.0, false, ++seed));
}
BENCHMARK(BM_PlannedControlStep)->Args({64, 100})->Args({32, 100})->Args({64, 50})->Args({128, 100})->Unit(benchmark::kMillisecond);

}  // namespace
