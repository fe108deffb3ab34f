// The learning step of `rdip train --local` (learn_step.h: sample a minibatch, one TQC update and,
// prioritized, the priority update), uniform against prioritized replay, in one run:
//   build/libs/trainer/trainer_bench --benchmark_repetitions=5 --benchmark_enable_random_interleaving=true
// TQC at its default sizes (2 critics x [256, 256] x 25 quantiles, actor [256, 256], batch 256),
// observation 10 and action 1, from a full store of 1M transitions (`rdip train`'s default
// --buffer), the deepest sum tree the local trainer meets. The environment steps and acting
// between updates are the same for both and not included (they are a few percent of the update
// at one update per transition: docs/benchmarks.md). Rates are per second of CPU time.
#include <benchmark/benchmark.h>

#include <vector>

#include "trainer/learn_step.h"

namespace {

using namespace rdip;

constexpr std::size_t kCapacity = 1'000'000;

replay::ReplayStore full_store(const replay::PriorityOptions& per, Rng& r) {
  auto store = std::move(replay::ReplayStore::create({10, 1}, kCapacity, per)).value();
  std::vector<float> obs(10), next(10);
  for (std::size_t i = 0; i < kCapacity; ++i) {
    for (auto& x : obs) x = static_cast<float>(r.uniform(-1, 1));
    for (auto& x : next) x = static_cast<float>(r.uniform(-1, 1));
    const float act = static_cast<float>(r.uniform(-1, 1));
    (void)store.add(obs.data(), &act, static_cast<float>(r.uniform(0, 1)), next.data(), r.uniform() < 0.01);
  }
  return store;
}

void run(benchmark::State& state, bool prioritized) {
  replay::PriorityOptions per;
  per.enabled = prioritized;
  Rng r(1);
  auto store = full_store(per, r);
  tqc::TqcOptions o;
  o.obs_size = 10;
  o.act_size = 1;
  auto agent = std::move(tqc::Agent::create(o)).value();
  trainer::LearnBuffers buffers;
  tqc::UpdateStats st;
  // Warm-up: workspaces, kernel choice, and (prioritized) priorities spread out by real TD errors.
  for (int i = 0; i < 20; ++i) (void)trainer::learn_step(store, agent, r, per, buffers, &st);
  for (auto _ : state) {
    if (!trainer::learn_step(store, agent, r, per, buffers, &st).ok()) {
      state.SkipWithError("learn_step failed");
      break;
    }
  }
  state.counters["updates/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

// The store's part alone: a batch of 256 sampled and, prioritized, its 256 priorities set.
void sample(benchmark::State& state, bool prioritized) {
  replay::PriorityOptions per;
  per.enabled = prioritized;
  Rng r(2);
  auto store = full_store(per, r);
  replay::Batch b;
  std::vector<float> td(256);
  for (auto _ : state) {
    if (!prioritized) {
      store.sample(r, 256, b);
      continue;
    }
    (void)store.sample_prioritized(r, 256, 0.4, b);
    for (auto& x : td) x = static_cast<float>(r.uniform(0, 2));
    (void)store.update_priorities(b.ids.data(), td.data(), 256);
  }
  state.counters["batches/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_SampleUniform(benchmark::State& s) { sample(s, false); }
void BM_SamplePrioritized(benchmark::State& s) { sample(s, true); }
void BM_LearnStepUniform(benchmark::State& s) { run(s, false); }
void BM_LearnStepPrioritized(benchmark::State& s) { run(s, true); }

BENCHMARK(BM_SampleUniform)->Unit(benchmark::kMicrosecond)->MinTime(1.0);
BENCHMARK(BM_SamplePrioritized)->Unit(benchmark::kMicrosecond)->MinTime(1.0);
BENCHMARK(BM_LearnStepUniform)->Unit(benchmark::kMillisecond)->MinTime(3.0);
BENCHMARK(BM_LearnStepPrioritized)->Unit(benchmark::kMillisecond)->MinTime(3.0);

}  // namespace
