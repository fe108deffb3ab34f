// The quantile Huber loss of TQC (Kuznetsov et al. 2020, Eq. 10; QR-DQN's Eq. 10 with kappa = 1),
// matching both reference implementations: tqc_pytorch's quantile_huber_loss_f and sb3-contrib's
// quantile_huber_loss as sb3-contrib's TQC calls it (sum_over_quantiles=False). Both take the
// plain mean over batch, critics, quantiles and targets:
//   L = 1/(B N M K) sum_{b,n,i,j} |tau_i - 1{delta < 0}| huber(delta),  delta = t_{b,j} - z_{b,n,i},
//   tau_i = (i + 0.5) / M,  huber(d) = |d| - 1/2 if |d| > 1 else d^2 / 2.
// sum_over_quantiles = true is sb3-contrib's other mode (QR-DQN): sum over i, mean over the rest,
// i.e. M times the above.
//
// Prioritized replay weights the loss per batch column b (Schaul et al. 2016, importance
// sampling): L_w = 1/(B N M K) sum_b w_b sum_{n,i,j} |tau_i - 1{delta < 0}| huber(delta), which is L
// with every w_b = 1; and its TD error per column is the mean |delta| over the column's
// (N M) x K pairs.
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
  // L_w and its gradient; weights (B) null means every w_b = 1 (then it equals evaluate() bit for
  // bit, as it does for weights of exactly 1). When abs_delta (B) is not null it receives each
  // column's mean |delta|.
  double evaluate_weighted(const ConstMatrixRef<S>& pred, const ConstMatrixRef<S>& target, const S* weights,
                           MatrixRef<S> d_pred, S* abs_delta);

  // Plain reference: the formula above, one pair at a time, all in double.
  // With weights (B) it is L_w; abs_delta (B) receives the mean |delta| per column.
  static double reference(const QuantileHuberOptions& options, const ConstMatrixRef<S>& pred,
                          const ConstMatrixRef<S>& target, Matrix<double>* d_pred,
                          const S* weights = nullptr, Vector<double>* abs_delta = nullptr);

 private:
  QuantileHuberOptions options_;
  Vector<S> tau_;        // N M: tau of each pred row
  Vector<S> row_loss_;   // N M: per-row partial sums of one column
  Vector<S> row_grad_;   // N M
  Vector<S> row_abs_;    // N M: per-row sums of |delta| (evaluate_weighted with abs_delta)
};

extern template class QuantileHuberLoss<float>;
extern template class QuantileHuberLoss<double>;

}  // namespace rdip::nn
