// TQC updates per second on one thread (issue 3: >= 150/s at the default sizes), and on two.
//   build/libs/tqc/tqc_bench --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
// Default: sb3-contrib's sizes for the RDIP observation (10) and action (1): 2 critics x
// [256, 256] x 25 quantiles, actor [256, 256], batch 256. Large: 3 critics x [512, 512, 512],
// actor [512, 512]. DefaultWeighted: the default update with prioritized replay's importance weights
// in and per-sample TD errors out. The fraction of time in matrix products comes from a profile (see
// docs/benchmarks.md).
#include <benchmark/benchmark.h>

#include <vector>

#include "core/rng.h"
#include "tqc/agent.h"

namespace {

void run(benchmark::State& state, rdip::tqc::TqcOptions o, bool weighted = false, int threads = 1) {
  o.obs_size = 10;
  o.act_size = 1;
  auto agent = std::move(rdip::tqc::Agent::create(o)).value();
  agent.set_threads(threads);
  const int B = o.batch_size;
  rdip::Rng r(1);
  std::vector<float> obs(10 * B), next(10 * B), act(B), rew(B), term(B, 0.0f);
  for (auto* v : {&obs, &next}) for (auto& x : *v) x = static_cast<float>(r.uniform(-1, 1));
  for (auto& x : act) x = static_cast<float>(r.uniform(-1, 1));
  for (auto& x : rew) x = static_cast<float>(r.uniform(0, 1));
  std::vector<float> weight(B), td(B);
  for (auto& x : weight) x = static_cast<float>(r.uniform(0.1, 1));
  const rdip::tqc::BatchView b{B, obs.data(), act.data(), rew.data(), next.data(), term.data(),
                               weighted ? weight.data() : nullptr};
  float* td_out = weighted ? td.data() : nullptr;
  for (int i = 0; i < 3; ++i) (void)agent.update(b, nullptr, td_out);  // warm-up: workspaces, kernel choice
  for (auto _ : state) (void)agent.update(b, nullptr, td_out);
  state.counters["updates/s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_TqcUpdateDefault(benchmark::State& s) { run(s, {}); }
void BM_TqcUpdateDefaultWeighted(benchmark::State& s) { run(s, {}, true); }
// The same update with its critics on two threads (Agent::set_threads; the same bits).
void BM_TqcUpdateDefaultTwoThreads(benchmark::State& s) { run(s, {}, false, 2); }

void BM_TqcUpdateLarge(benchmark::State& s) {
  rdip::tqc::TqcOptions o;
  o.n_critics = 3;
  o.critic_hidden = {512, 512, 512};
  o.actor_hidden = {512, 512};
  run(s, o);
}

BENCHMARK(BM_TqcUpdateDefault)->Unit(benchmark::kMillisecond)->MinTime(3.0);
BENCHMARK(BM_TqcUpdateDefaultWeighted)->Unit(benchmark::kMillisecond)->MinTime(3.0);
BENCHMARK(BM_TqcUpdateDefaultTwoThreads)->Unit(benchmark::kMillisecond)->MinTime(3.0)->UseRealTime();
BENCHMARK(BM_TqcUpdateLarge)->Unit(benchmark::kMillisecond)->MinTime(3.0);

}  // namespace
