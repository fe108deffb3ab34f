// Benchmarks of rdip::nn on one thread. GFLOP/s counts the matrix products only (2 m n k each).
//   BM_MlpStep/<width>/<kernel>: forward + backward (parameter gradients; input gradients of
//     every layer but the first) + Adam for an MLP 14 -> width -> width -> 25 at batch 256.
//   BM_Gemm/<m>/<n>/<k>: one product of the active kernel.
//   BM_QuantileHuber: TQC's critic loss and its gradient at default sizes.
//   BM_TqcLikeUpdate: the network work of one TQC update at default sizes (see below).
// <kernel> indexes gemm_kernels(): 0 = the build's flags, 1 = x86-64-v3, 2 = x86-64-v4 (portable
// builds); kernels this CPU cannot run are skipped.
#include <benchmark/benchmark.h>

#include <algorithm>

#include "nn/adam.h"
#include "nn/gemm.h"
#include "nn/mlp.h"
#include "nn/polyak.h"
#include "nn/quantile_huber.h"
#include "nn/squashed_gaussian.h"
#include "nn/testing.h"

namespace rdip::nn {
namespace {

using testing::random_matrix;

// Matrix FLOPs of forward + backward (parameter gradients; dx for layers after the first).
double mlp_step_flops(const MlpShape& shape, Index batch, bool input_grad_of_first) {
  const auto d = shape.dims();
  double flops = 0;
  for (std::size_t l = 0; l + 1 < d.size(); ++l) {
    const double mnk = 2.0 * static_cast<double>(d[l] * d[l + 1] * batch);
    flops += 2 * mnk;                                   // y = W x, dW = dy x^T
    if (l > 0 || input_grad_of_first) flops += mnk;     // dx = W^T dy
  }
  return flops;
}

bool select_kernel(benchmark::State& state, int index) {
  const auto kernels = gemm_kernels();
  if (index >= static_cast<int>(kernels.size()) || !kernels[static_cast<std::size_t>(index)].runnable) {
    state.SkipWithError("kernel not available on this build/CPU");
    return false;
  }
  const auto& k = kernels[static_cast<std::size_t>(index)];
  if (!use_gemm_kernel(k.kernel).ok()) return false;
  state.SetLabel(k.name);
  return true;
}

void BM_MlpStep(benchmark::State& state) {
  const Index width = state.range(0), batch = 256;
  const GemmKernel before = active_gemm_kernel();
  if (!select_kernel(state, static_cast<int>(state.range(1)))) return;
  const MlpShape shape{14, {width, width}, 25};
  Mlp<float> net(shape, batch);
  Rng rng(1);
  net.init_pytorch_default(rng);
  AdamState<float> adam(net.num_params());
  const Matrix<float> x = random_matrix<float>(rng, 14, batch);
  const Matrix<float> dy = random_matrix<float>(rng, 25, batch, 1e-3);
  for (auto _ : state) {
    net.forward(x);
    net.backward(dy);
    adam_step<float>({}, adam, net.params(), net.grads());
    benchmark::DoNotOptimize(net.params().data());
  }
  state.counters["GFLOP/s"] = benchmark::Counter(mlp_step_flops(shape, batch, false) * 1e-9,
                                                 benchmark::Counter::kIsIterationInvariantRate);
  (void)use_gemm_kernel(before);
}
BENCHMARK(BM_MlpStep)->ArgsProduct({{256, 512}, {0, 1, 2}})->ArgNames({"width", "kernel"})
    ->Unit(benchmark::kMicrosecond);

void BM_Gemm(benchmark::State& state) {
  const Index m = state.range(0), n = state.range(1), k = state.range(2);
  Rng rng(2);
  const Matrix<float> a = random_matrix<float>(rng, m, k), b = random_matrix<float>(rng, k, n);
  Matrix<float> c(m, n);
  state.SetLabel(gemm_kernel_name(active_gemm_kernel()));
  for (auto _ : state) {
    matmul<float>(a, Transpose::kNo, b, Transpose::kNo, c);
    benchmark::DoNotOptimize(c.data());
  }
  state.counters["GFLOP/s"] = benchmark::Counter(2.0 * static_cast<double>(m * n * k) * 1e-9,
                                                 benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_Gemm)->Args({256, 256, 256})->Args({256, 256, 14})->Args({25, 256, 256})
    ->Args({512, 256, 512})->Args({256, 1, 256})->ArgNames({"m", "n", "k"});

void BM_QuantileHuber(benchmark::State& state) {
  const Index batch = 256, n = 2, m = 25, k = 46;
  Rng rng(3);
  const Matrix<float> pred = random_matrix<float>(rng, n * m, batch);
  Matrix<float> target = random_matrix<float>(rng, k, batch);
  for (Index b = 0; b < batch; ++b) std::sort(target.col(b).data(), target.col(b).data() + k);
  Matrix<float> d(n * m, batch);
  QuantileHuberLoss<float> loss({n, m, false});
  for (auto _ : state) benchmark::DoNotOptimize(loss.evaluate(pred, target, d));
  state.counters["pairs/s"] = benchmark::Counter(static_cast<double>(batch * n * m * k),
                                                 benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_QuantileHuber)->Unit(benchmark::kMicrosecond);

// The network work of one TQC update (sb3-contrib's TQC.train, one gradient step) at the default
// sizes: 2 critics [256, 256] -> 25 on obs + act = 13 + 1, 2 dropped per critic, actor
// [256, 256] -> 2, batch 256. Policy on obs and next_obs, target critics on the next state,
// sorting and truncating the target atoms, critic loss/backward/Adam, policy loss through both
// critics (input gradients only)/backward/Adam, Polyak averaging. What libs/tqc adds (replay
// sampling, the entropy coefficient) is not here; this bounds the updates/s it can reach.
void BM_TqcLikeUpdate(benchmark::State& state) {
  constexpr Index kObs = 13, kAct = 1, kM = 25, kDrop = 2, kCritics = 2, kBatch = 256;
  constexpr Index kTargets = kCritics * (kM - kDrop);
  const MlpShape critic_shape{kObs + kAct, {256, 256}, kM};
  const MlpShape actor_shape{kObs, {256, 256}, 2 * kAct};
  Rng rng(4);
  std::vector<Mlp<float>> critics, targets;
  std::vector<AdamState<float>> critic_adam;
  for (Index c = 0; c < kCritics; ++c) {
    critics.emplace_back(critic_shape, kBatch);
    critics.back().init_pytorch_default(rng);
    targets.push_back(critics.back());
    critic_adam.emplace_back(critics.back().num_params());
  }
  Mlp<float> actor(actor_shape, kBatch);
  actor.init_pytorch_default(rng);
  AdamState<float> actor_adam(actor.num_params());
  MlpWorkspace<float> actor_next_ws(actor_shape, kBatch);
  SquashedGaussian<float> pi(kAct, kBatch), pi_next(kAct, kBatch);
  QuantileHuberLoss<float> loss({kCritics, kM, false});
  const AdamOptions adam{3e-4};

  const Matrix<float> obs = random_matrix<float>(rng, kObs, kBatch);
  const Matrix<float> next_obs = random_matrix<float>(rng, kObs, kBatch);
  const Matrix<float> act = random_matrix<float>(rng, kAct, kBatch, 0.5);
  const Matrix<float> noise = random_matrix<float>(rng, kAct, kBatch);
  const Matrix<float> reward = random_matrix<float>(rng, 1, kBatch);
  Matrix<float> critic_in(kObs + kAct, kBatch), all_next(kCritics * kM, kBatch), target_atoms(kTargets, kBatch);
  Matrix<float> current(kCritics * kM, kBatch), d_current(kCritics * kM, kBatch);
  Matrix<float> d_action(kAct, kBatch), d_logp(1, kBatch);
  const Matrix<float> d_q = Matrix<float>::Constant(kM, kBatch, -1.0f / static_cast<float>(kCritics * kM * kBatch));

  for (auto _ : state) {
    // Policy on obs (kept for the actor loss) and on next_obs.
    pi.forward(actor.forward(obs), noise);
    pi_next.forward(actor.forward(next_obs, actor_next_ws), noise);
    // Target atoms: target critics on (next_obs, next_action), sorted, top dropped.
    critic_in.topRows(kObs) = next_obs;
    critic_in.bottomRows(kAct) = pi_next.action();
    for (Index c = 0; c < kCritics; ++c) all_next.middleRows(c * kM, kM) = targets[static_cast<std::size_t>(c)].forward(critic_in);
    for (Index b = 0; b < kBatch; ++b) {
      std::sort(all_next.col(b).data(), all_next.col(b).data() + kCritics * kM);
      target_atoms.col(b) = (reward(0, b) + 0.99f * (all_next.col(b).head(kTargets).array() - 0.1f * pi_next.log_prob()(0, b))).matrix();
    }
    // Critic update.
    critic_in.topRows(kObs) = obs;
    critic_in.bottomRows(kAct) = act;
    for (Index c = 0; c < kCritics; ++c) current.middleRows(c * kM, kM) = critics[static_cast<std::size_t>(c)].forward(critic_in);
    benchmark::DoNotOptimize(loss.evaluate(current, target_atoms, d_current));
    for (Index c = 0; c < kCritics; ++c) {
      auto& critic = critics[static_cast<std::size_t>(c)];
      critic.backward(d_current.middleRows(c * kM, kM));
      adam_step<float>(adam, critic_adam[static_cast<std::size_t>(c)], critic.params(), critic.grads());
    }
    // Actor update through both critics (input gradients only).
    critic_in.bottomRows(kAct) = pi.action();
    d_action.setZero();
    for (auto& critic : critics) {
      critic.forward(critic_in);
      d_action += critic.backward(d_q, ParamGrad::kSkip, InputGrad::kCompute).bottomRows(kAct);
    }
    d_logp.setConstant(0.1f / static_cast<float>(kBatch));
    actor.backward(pi.backward(d_action, d_logp));
    adam_step<float>(adam, actor_adam, actor.params(), actor.grads());
    for (Index c = 0; c < kCritics; ++c) {
      polyak_update<float>(targets[static_cast<std::size_t>(c)].params(), critics[static_cast<std::size_t>(c)].params(), 0.005);
    }
  }
  // Matrix work: actor 2 forwards + 1 backward (no dx of layer 0); critics: targets 2 forwards,
  // online 2 forwards + 2 backward, then 2 forwards + 2 input-only backward.
  auto fwd = [](const MlpShape& s) { return mlp_step_flops(s, kBatch, true) / 3.0; };  // 2mnk sum
  const double critic_fwd = fwd(critic_shape), actor_fwd = fwd(actor_shape);
  const double flops = 2 * actor_fwd + mlp_step_flops(actor_shape, kBatch, false) - actor_fwd +
                       kCritics * (critic_fwd + mlp_step_flops(critic_shape, kBatch, false) + 2 * critic_fwd);
  state.counters["GFLOP/s"] = benchmark::Counter(flops * 1e-9, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["updates/s"] = benchmark::Counter(1, benchmark::Counter::kIsIterationInvariantRate);
  state.SetLabel(gemm_kernel_name(active_gemm_kernel()));
}
BENCHMARK(BM_TqcLikeUpdate)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace rdip::nn
