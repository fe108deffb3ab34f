// Behaviour cloning toward demonstrated actions, the term a TQC actor update adds on the
// demonstration columns of a minibatch (trainer/demos.h; TD3+BC, Fujimoto & Gu 2021, scales it
// by the critics' mean |Q| so that the weight is free of the reward's scale):
//   L_bc = (lambda / B) * sum over columns j in [from, B) of ||a_j - d_j||^2,
// a_j = tanh(mean_j), the actor's deterministic action (the exported policy's; cloning the
// reparameterised sample instead would also shrink the policy's spread and fight the entropy
// term), d_j the demonstrated one (clamped to +-0.999, which tanh can reach). The sum is over
// B, so the weight of the term grows with the demonstrations' share of the batch.
// add_bc_gradient: the gradient with respect to a, added to d_action (act_size x B).
// add_bc_gradient_on_mean: the same through tanh, added to d_mean (act_size x B) for
// mean (act_size x B). Both return the mean of ||a_j - d_j||^2 over those columns (for progress
// reports; 0 when there are none).
#pragma once

#include <algorithm>

#include "nn/types.h"

namespace rdip::tqc {

template <class ActionMatrix, class GradMatrix>
float add_bc_gradient(const ActionMatrix& action, const float* demo_act, int from, float lambda, GradMatrix& d_action) {
  const nn::Index A = action.rows(), B = action.cols();
  if (from < 0 || from >= B) return 0.0f;
  double sq = 0;
  const float scale = 2.0f * lambda / static_cast<float>(B);
  for (nn::Index j = from; j < B; ++j)
    for (nn::Index a = 0; a < A; ++a) {
      // tanh never reaches +-1 (a planner's clamped actions often are): aim just inside.
      const float target = std::clamp(demo_act[j * A + a], -0.999f, 0.999f);
      const float e = action(a, j) - target;
      sq += static_cast<double>(e) * e;
      d_action(a, j) += scale * e;
    }
  return static_cast<float>(sq / static_cast<double>(B - from));
}

// a_work: act_size x B scratch (holds tanh(mean) afterwards).
template <class MeanMatrix, class GradMatrix>
float add_bc_gradient_on_mean(const MeanMatrix& mean, const float* demo_act, int from, float lambda,
                              nn::Matrix<float>& a_work, nn::Matrix<float>& g_work, GradMatrix& d_mean) {
  const nn::Index B = mean.cols();
  if (from < 0 || from >= B) return 0.0f;
  a_work = mean.array().tanh().matrix();
  g_work.setZero(mean.rows(), B);
  const float mse = add_bc_gradient(a_work, demo_act, from, lambda, g_work);
  d_mean += (g_work.array() * (1.0f - a_work.array().square())).matrix();  // d tanh(m) / dm = 1 - tanh^2
  return mse;
}

}  // namespace rdip::tqc
