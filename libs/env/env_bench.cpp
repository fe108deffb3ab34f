// Agent steps per second of the training environment on one core (issue: >= 1M/s batched).
// One agent step = 10 RK4 steps of Eq. (6) + observation + reward + limits + auto-reset.
// The *Spread/Encoders/Compensated/Observer/Latency cases price the deployed-path options
// (docs/environment.md; the last two the model-based rate estimates, each 1 ms sample).
//   build/libs/env/env_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <vector>

#include "env/batch_env.h"

namespace {

void run(benchmark::State& state, rdip::env::EnvOptions o) {
  const int n = static_cast<int>(state.range(0));
  auto env = rdip::env::BatchEnv::create(o, n);
  std::vector<float> actions(n);
  for (int i = 0; i < n; ++i) actions[i] = 0.3f * ((i % 7) - 3);
  rdip::env::StepOutput out;
  for (auto _ : state) {
    env->step(actions.data(), out);
    benchmark::DoNotOptimize(out.reward.data());
  }
  state.counters["agent_steps/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * n, benchmark::Counter::kIsRate);
}

rdip::env::EnvOptions with(void (*f)(rdip::env::EnvOptions&)) {
  rdip::env::EnvOptions o;
  f(o);
  return o;
}

void BM_EnvStep(benchmark::State& s) { run(s, {}); }
void BM_EnvStepReferenceKernel(benchmark::State& s) {
  run(s, with([](rdip::env::EnvOptions& o) { o.reference_kernel = true; }));
}
void BM_EnvStepParamSpread(benchmark::State& s) {
  run(s, with([](rdip::env::EnvOptions& o) { o.param_spread = 0.1; }));
}
void BM_EnvStepEncoders(benchmark::State& s) {  // with the backward difference
  run(s, with([](rdip::env::EnvOptions& o) {
    o.encoders = rdip::env::rig_encoders();
    o.encoders.rates = rdip::env::RateEstimate::kDifference;
  }));
}
void BM_EnvStepCompensated(benchmark::State& s) {
  run(s, with([](rdip::env::EnvOptions& o) {
    o.encoders = rdip::env::rig_encoders();
    o.encoders.rates = rdip::env::RateEstimate::kCompensated;
  }));
}
void BM_EnvStepObserver(benchmark::State& s) {
  run(s, with([](rdip::env::EnvOptions& o) {
    o.encoders = rdip::env::rig_encoders();
    o.encoders.rates = rdip::env::RateEstimate::kObserver;
  }));
}
void BM_EnvStepLatency(benchmark::State& s) {
  run(s, with([](rdip::env::EnvOptions& o) { o.latency_steps = 2; }));
}

BENCHMARK(BM_EnvStep)->Arg(1)->Arg(16)->Arg(256)->Arg(1024);
BENCHMARK(BM_EnvStepReferenceKernel)->Arg(1)->Arg(1024);
BENCHMARK(BM_EnvStepParamSpread)->Arg(16)->Arg(1024);
BENCHMARK(BM_EnvStepEncoders)->Arg(16)->Arg(1024);
BENCHMARK(BM_EnvStepCompensated)->Arg(16)->Arg(1024);
BENCHMARK(BM_EnvStepObserver)->Arg(16)->Arg(1024);
BENCHMARK(BM_EnvStepLatency)->Arg(16)->Arg(1024);

}  // namespace
