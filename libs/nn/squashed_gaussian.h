// The tanh-squashed diagonal Gaussian policy head of SAC/TQC (Haarnoja et al. 2018, App. C),
// as stable-baselines3 computes it (SquashedDiagGaussianDistribution with its epsilon 1e-6, and
// the actor's clamp of log_std to [LOG_STD_MIN, LOG_STD_MAX] = [-20, 2]).
//
// Input: the actor's output head = [mean; log_std], 2A x B, and standard normal noise eps, A x B,
// drawn by the caller (reparameterisation). Per column, with l = clamp(log_std), std = exp(l):
//   u = mean + std * eps,   a = tanh(u),
//   log pi(a) = sum_i [ -eps_i^2 / 2 - l_i - log(2 pi) / 2 - log(1 - a_i^2 + 1e-6) ].
// The Gaussian term uses eps itself. sb3 evaluates Normal(mean, std).log_prob(u), i.e.
// -((u - mean) / std)^2 / 2: the same number unless std is so small next to |mean| that u - mean
// loses its digits (std below ~1e-7 |mean| in float32, where sb3 gets 0 for the term).
// backward takes dL/da (A x B) and dL/dlog pi (1 x B) and returns dL/dhead (2A x B), treating eps
// as a constant; as with torch.clamp, log_std entries outside [-20, 2] get zero gradient (the
// bounds themselves pass it).
//
// Buffers for B up to max_batch are allocated at construction (a larger batch grows them once).
// The views returned stay valid until the next forward. Not thread-safe.
#pragma once

#include "nn/types.h"

namespace rdip::nn {

struct SquashedGaussianOptions {
  double log_std_min = -20.0;
  double log_std_max = 2.0;
  double epsilon = 1e-6;  // inside log(1 - tanh(u)^2 + epsilon)
};

template <class S>
class SquashedGaussian {
 public:
  SquashedGaussian(Index action_dim, Index max_batch, SquashedGaussianOptions options = {});

  Index action_dim() const { return action_dim_; }

  void forward(const ConstMatrixRef<S>& head, const ConstMatrixRef<S>& noise);
  ConstMatrixMap<S> action() const { return {action_.data(), action_dim_, batch_}; }
  ConstMatrixMap<S> log_prob() const { return {log_prob_.data(), 1, batch_}; }

  ConstMatrixMap<S> backward(const ConstMatrixRef<S>& d_action, const ConstMatrixRef<S>& d_log_prob);

  // tanh(mean), the deterministic action used for evaluation. out: A x B.
  static void mean_action(const ConstMatrixRef<S>& head, MatrixRef<S> out);

 private:
  void reserve(Index batch);

  Index action_dim_;
  SquashedGaussianOptions options_;
  Index batch_ = 0;
  Matrix<S> action_;     // A x capacity, tanh(u)
  Matrix<S> std_noise_;  // A x capacity, std * eps
  Matrix<S> in_range_;   // A x capacity, 1 where log_std was within the clamp bounds, else 0
  Matrix<S> log_prob_;   // 1 x capacity
  Matrix<S> d_head_;     // 2A x capacity
};

extern template class SquashedGaussian<float>;
extern template class SquashedGaussian<double>;

}  // namespace rdip::nn
