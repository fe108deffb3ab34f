// The price of a reference that knows its error (issue 26): one 2 s chaotic run (arm spinning at
// 3 rad/s, undamped, near EP3; cvode_check_test.cpp's kChaotic[2]) sampled every 1 ms, through
// RK4 at 1 ms, CVODE at the old defaults (rtol 1e-10, atol 1e-12, order up to 12), CVODE at the
// reference's defaults, and the whole cvode_check: old (no estimate) against new (the estimate's
// second solve at rtol 3e-16 included). The worker check is like the *Restarts rows: its input
// is held per 10 ms agent step, and CVODE restarts at every step.
//   build/libs/model/cvode_bench --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "model/cvode_check.h"

namespace {

using namespace rdip::model;

const State kX0{0, -0.4, 0.1, 3, 2, 2};

Coefficients undamped() {
  Params p;
  p.c1 = p.c2 = 0;
  return coefficients(p);
}

InputSignal input(bool restarts) {
  if (!restarts) return {{0.0, 0.0}};
  InputSignal in;
  for (int k = 0; k < 200; ++k) in.push_back({0.01 * k, 0.0});
  return in;
}

CvodeOptions old_defaults() {
  CvodeOptions o;
  o.rtol = 1e-10, o.atol = 1e-12, o.max_order = 12;
  return o;
}

void simulate_with(benchmark::State& state, Integrator integrator, const CvodeOptions& cvode, bool restarts) {
  const Coefficients h = undamped();
  const InputSignal in = input(restarts);
  SimOptions o;
  o.integrator = integrator, o.duration = 2, o.sample = 1e-3, o.cvode = cvode;
  for (auto _ : state) {
    auto r = simulate(h, kX0, in, o);
    if (!r) state.SkipWithError(r.message().c_str());
    benchmark::DoNotOptimize(r->back().x.alpha);
  }
}

void check_with(benchmark::State& state, const CvodeOptions& cvode, bool estimate, bool restarts) {
  const Coefficients h = undamped();
  const InputSignal in = input(restarts);
  DivergenceOptions o;
  o.cvode = cvode, o.estimate_reference = estimate;
  for (auto _ : state) {
    auto r = cvode_check(h, kX0, in, 2.0, o);
    if (!r) state.SkipWithError(r.message().c_str());
    benchmark::DoNotOptimize(r->max_angle_error);
  }
}

void BM_Rk4(benchmark::State& s) { simulate_with(s, Integrator::kRk4, {}, false); }
void BM_CvodeOldDefaults(benchmark::State& s) { simulate_with(s, Integrator::kCvode, old_defaults(), false); }
void BM_CvodeReference(benchmark::State& s) { simulate_with(s, Integrator::kCvode, {}, false); }
void BM_CheckOld(benchmark::State& s) { check_with(s, old_defaults(), false, false); }
void BM_CheckReferenceWithEstimate(benchmark::State& s) { check_with(s, {}, true, false); }
void BM_CheckOldRestarts(benchmark::State& s) { check_with(s, old_defaults(), false, true); }
void BM_CheckReferenceWithEstimateRestarts(benchmark::State& s) { check_with(s, {}, true, true); }

BENCHMARK(BM_Rk4)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CvodeOldDefaults)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CvodeReference)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CheckOld)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CheckReferenceWithEstimate)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CheckOldRestarts)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CheckReferenceWithEstimateRestarts)->Unit(benchmark::kMillisecond);

}  // namespace
