// "No per-update heap allocation": after a warm-up, forward + backward + Adam (+ the TQC heads and
// Polyak averaging) run with zero calls into the allocator, for every float GEMM kernel this CPU
// can run, at TQC's default sizes and at 512 wide.
#include <gtest/gtest.h>

#include <cstdlib>
#include <iostream>
#include <thread>

#include "nn/adam.h"
#include "nn/alloc_counter.h"
#include "nn/gemm.h"
#include "nn/mlp.h"
#include "nn/polyak.h"
#include "nn/quantile_huber.h"
#include "nn/squashed_gaussian.h"
#include "nn/testing.h"

namespace rdip::nn {
namespace {

using testing::random_matrix;
using testing::start_counting_allocations;
using testing::stop_counting_allocations;

void* volatile g_sink;

TEST(nnAlloc, CounterSeesAllocations) {
  start_counting_allocations();
  g_sink = std::malloc(64);
  std::free(g_sink);
  g_sink = new Matrix<float>(300, 300);
  delete static_cast<Matrix<float>*>(g_sink);
  const auto n = stop_counting_allocations();
  EXPECT_EQ(n, 3);  // malloc, operator new, Eigen's aligned buffer
}

// One TQC-shaped update: critic forward/backward on (obs, act) with the quantile Huber loss and
// Adam; the actor's forward, squashed Gaussian, backprop through the critic to the action
// (no critic parameter gradients) and Adam; Polyak averaging of a target critic; batch-1 inference.
struct Update {
  static constexpr Index kObs = 12, kAct = 2, kQuantiles = 25, kTargets = 23;
  Index batch;
  Mlp<float> critic, target_critic, actor;
  MlpWorkspace<float> actor_next;
  SquashedGaussian<float> head;
  QuantileHuberLoss<float> loss{{1, kQuantiles, false}};
  AdamState<float> critic_adam, actor_adam;
  AdamOptions adam;
  Matrix<float> obs_act, obs, noise, targets, d_pred, d_q, d_logp, one_obs;

  Update(Index width, Index b)
      : batch(b),
        critic({kObs + kAct, {width, width}, kQuantiles}, b),
        target_critic(critic),
        actor({kObs, {width, width}, 2 * kAct}, b),
        actor_next({kObs, {width, width}, 2 * kAct}, b),
        head(kAct, b),
        critic_adam(critic.num_params()),
        actor_adam(actor.num_params()) {
    Rng rng(1);
    critic.init_pytorch_default(rng);
    actor.init_pytorch_default(rng);
    obs_act = random_matrix<float>(rng, kObs + kAct, b);
    obs = random_matrix<float>(rng, kObs, b);
    noise = random_matrix<float>(rng, kAct, b);
    targets = random_matrix<float>(rng, kTargets, b);
    d_pred.resize(kQuantiles, b);
    d_q = Matrix<float>::Constant(kQuantiles, b, -1.0f / static_cast<float>(kQuantiles * b));
    d_logp = Matrix<float>::Constant(1, b, 0.2f / static_cast<float>(b));
    one_obs = random_matrix<float>(rng, kObs, 1);
  }

  void run() {
    // Critic.
    const auto z = critic.forward(obs_act);
    loss.evaluate(z, targets, d_pred);
    critic.backward(d_pred);
    adam_step<float>(adam, critic_adam, critic.params(), critic.grads());
    // Actor: next-state actions in a second workspace, then the policy loss through the critic.
    actor.forward(obs, actor_next);
    const auto out = actor.forward(obs);
    head.forward(out, noise);
    obs_act.bottomRows(kAct) = head.action();
    critic.forward(obs_act);
    const auto dx = critic.backward(d_q, ParamGrad::kSkip, InputGrad::kCompute);
    const auto d_head = head.backward(dx.bottomRows(kAct), d_logp);
    actor.backward(d_head);
    adam_step<float>(adam, actor_adam, actor.params(), actor.grads());
    polyak_update<float>(target_critic.params(), critic.params(), 0.005);
    // Acting: one observation.
    actor.forward(one_obs, actor_next);
  }
};

void expect_no_allocations(Index width, Index batch) {
  Update u(width, batch);
  u.run();  // warm-up: workspaces at their final size, Eigen's cache sizes queried
  start_counting_allocations();
  for (int i = 0; i < 3; ++i) u.run();
  const auto n = stop_counting_allocations();
  EXPECT_EQ(n, 0) << "width " << width << ", batch " << batch << ": " << n
                  << " allocations in 3 updates";
}

TEST(nnAlloc, NoAllocationPerUpdateWithEveryKernel) {
  const GemmKernel before = active_gemm_kernel();
  for (const auto& info : gemm_kernels()) {
    if (!info.runnable) continue;
    ASSERT_TRUE(use_gemm_kernel(info.kernel).ok());
    SCOPED_TRACE(info.name);
    std::cout << info.name << "\n";
    expect_no_allocations(256, 256);
    expect_no_allocations(512, 256);
  }
  ASSERT_TRUE(use_gemm_kernel(before).ok());
}

// The GEMM packing buffers live on the stack (up to 1 MiB each, see gemm_kernel.inc): a worker
// thread with the default stack runs the largest shape we budget for, 512 wide at batch 512.
TEST(nnAlloc, WorkerThreadRunsTheLargestBudgetedShape) {
  std::int64_t allocations = -1;
  std::thread worker([&] {
    Update u(512, 512);
    u.run();
    start_counting_allocations();
    u.run();
    allocations = stop_counting_allocations();
  });
  worker.join();
  EXPECT_EQ(allocations, 0);
}

TEST(nnAlloc, SmallerBatchAfterWarmUpDoesNotAllocate) {
  Mlp<float> net({14, {256, 256}, 25}, 256);
  AdamState<float> state(net.num_params());
  Rng rng(2);
  net.init_pytorch_default(rng);
  const Matrix<float> x = random_matrix<float>(rng, 14, 256), dy = random_matrix<float>(rng, 25, 256);
  net.forward(x);
  net.backward(dy);
  start_counting_allocations();
  for (Index b : {128, 1, 37, 256}) {
    net.forward(x.leftCols(b));
    net.backward(dy.leftCols(b), ParamGrad::kOverwrite, InputGrad::kCompute);
    adam_step<float>({}, state, net.params(), net.grads());
  }
  EXPECT_EQ(stop_counting_allocations(), 0);
}

// Prioritized replay's weighted loss with its per-sample |delta| output does not allocate either.
TEST(nnAlloc, WeightedLossDoesNotAllocate) {
  Rng rng(3);
  QuantileHuberLoss<float> loss({1, 25, false});
  const Matrix<float> pred = random_matrix<float>(rng, 25, 256), target = random_matrix<float>(rng, 46, 256);
  Matrix<float> d(25, 256);
  Vector<float> w = Vector<float>::Constant(256, 0.5f), abs_delta(256);
  loss.evaluate_weighted(pred, target, w.data(), d, abs_delta.data());
  start_counting_allocations();
  loss.evaluate_weighted(pred, target, w.data(), d, abs_delta.data());
  loss.evaluate_weighted(pred, target, nullptr, d, abs_delta.data());
  EXPECT_EQ(stop_counting_allocations(), 0);
}

}  // namespace
}  // namespace rdip::nn
