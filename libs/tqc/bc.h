// Behaviour cloning toward demonstrated actions, the term a TQC actor update adds on the
// demonstration columns of a minibatch (trainer/demos.h; TD3+BC, Fujimoto & Gu 2021, scales it
// by the critics' mean |Q| so that the weight is free of the reward's scale):
//   L_bc = (lambda / B) * sum over columns j in [from, B) of ||a_j - d_j||^2,
// a_j the actor's reparameterised action, d_j the demonstrated one. Its gradient with respect to
// a is added to d_action (act_size x B); the mean of ||a_j - d_j||^2 over those columns is
// returned (for progress reports; 0 when there are none).
#pragma once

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
      const float e = action(a, j) - demo_act[j * A + a];
      sq += static_cast<double>(e) * e;
      d_action(a, j) += scale * e;
    }
  return static_cast<float>(sq / static_cast<double>(B - from));
}

}  // namespace rdip::tqc
