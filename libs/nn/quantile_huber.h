// The quantile Huber loss of TQC (Kuznetsov et al. 2020, Eq. 10; QR-DQN's Eq. 10 with kappa = 1),
// matching both reference implementations: tqc_pytorch's quantile_huber_loss_f and sb3-contrib's
// quantile_huber_loss as sb3-contrib's TQC calls it (sum_over_quantiles=False). Both take the
// plain mean over batch, critics, quantiles and targets:
//   L = 1/(B N M K) sum_{b,n,i,j} |tau_i - 1{delta < 0}| huber(delta),  delta = t_{b,j} - z_{b,n,i},
//   tau_i = (i + 0.5) / M,  huber(d) = |d| - 1/2 if |d| > 1 else d^2 / 2.
// sum_over_quantiles = true is sb3-contrib's other mode (QR-DQN): sum over i, mean over the rest,
// i.e. M times the above.
//
// Layout: pred is (N M) x B, critic n's quantile i in row n M + i (the memory of sb3's
// (B, N, M) tensor); target is K x B and is a constant (no gradient), already sorted and
// truncated by the caller; the loss does not rely on the order. d_pred gets dL/dpred.
// Buffers are allocated at construction; evaluate never allocates. Not thread-safe.
#pragma once

#include "nn/types.h"

namespace rdip::nn {

struct QuantileHuberOptions {
  Index n_critics = 2;     // N
  Index n_quantiles = 25;  // M, per critic
  bool sum_over_quantiles = false;
};

template <class S>
class QuantileHuberLoss {
 public:
  explicit QuantileHuberLoss(QuantileHuberOptions options);

  // The loss; also writes dL/dpred ((N M) x B) into d_pred. Reductions run in double.
  double evaluate(const ConstMatrixRef<S>& pred, const ConstMatrixRef<S>& target,
                  MatrixRef<S> d_pred);
  double evaluate(const ConstMatrixRef<S>& pred, const ConstMatrixRef<S>& target);

  // Plain reference: the formula above, one pair at a time, all in double.
  static double reference(const QuantileHuberOptions& options, const ConstMatrixRef<S>& pred,
                          const ConstMatrixRef<S>& target, Matrix<double>* d_pred);

 private:
  QuantileHuberOptions options_;
  Vector<S> tau_;        // N M: tau of each pred row
  Vector<S> row_loss_;   // N M: per-row partial sums of one column
  Vector<S> row_grad_;   // N M
};

extern template class QuantileHuberLoss<float>;
extern template class QuantileHuberLoss<double>;

}  // namespace rdip::nn
