// Distillation: a policy fitted by supervised regression to a teacher's labels (`rdip-lab distill`;
// with labels on the student's own states, from `rdip-lab demos --label-only`, this is one DAgger
// iteration, Ross et al. 2011). The loss is behaviour cloning's (tqc/bc.h) on every column:
//   L = (1 / B) sum_j ||tanh(mlp(o_j)) - clamp(d_j, +-0.999)||^2,
// minimised by Adam over shuffled minibatches, epoch after epoch. A fixed share of the labels,
// drawn once by the seed in blocks of consecutive labels (an episode's labels are alike: held out
// one by one, their neighbours in the fit would flatter the error), is held out: after each
// epoch its mean squared error is measured, and
// the weights of the best epoch (the start counts as epoch 0) are the result, so a fit that only
// overfits leaves the policy as it was (or, asked, the last epoch's: the held-out error weighs
// every state alike, and the closed loop may prefer a closer fit near the equilibria). Deterministic for a seed. The exported policy carries no
// log-std head, so only the deterministic action is fitted.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/result.h"
#include "policy/policy.h"

namespace rdip::tqc {

struct DistillOptions {
  int epochs = 20;
  int batch_size = 256;
  double lr = 1e-4;       // Adam (PyTorch's other defaults)
  double holdout = 0.1;   // share of the labels kept out of the fit, to choose the epoch by
  int holdout_block = 1000;  // consecutive labels held out together (1: one by one)
  bool keep_best = true;     // the best epoch's weights; false: the last epoch's
  // A sign-flip symmetry of the task (policy::mirror_coordinates for the RDIP): the mirror image of
  // a label negates these observation coordinates and the action. Each training column is
  // mirrored with probability 1/2 (the held-out error is measured on the labels as they are).
  // Empty: off.
  std::vector<int> mirror;
  std::uint64_t seed = 0;

  std::vector<std::string> validate() const;  // every problem, naming the field
};

struct DistillEpoch {
  int epoch = 0;             // 0: before any update
  double train_mse = 0;      // mean over the epoch's minibatches (0 at epoch 0)
  double holdout_mse = 0;
};

struct DistillResult {
  std::vector<DistillEpoch> epochs;  // epoch 0 first
  int best_epoch = 0;                // the lowest held-out error (the policy's weights with keep_best)
  std::size_t train = 0, held_out = 0;
};

// Fits `policy` to labels (act_size x n, column j the label of obs column j, obs_size x n).
// `on_epoch` after each epoch (and for epoch 0); `stop` ends the fit after the current minibatch
// (the best epoch so far is kept). Errors: invalid options, n too small to hold out one label
// and train on one minibatch, a non-finite observation or label; the policy is unchanged then.
Result<DistillResult> distill(policy::Policy& policy, const float* obs, const float* labels, std::size_t n,
                              const DistillOptions& options, const std::atomic<bool>* stop = nullptr,
                              const std::function<void(const DistillEpoch&)>& on_epoch = {});

}  // namespace rdip::tqc
