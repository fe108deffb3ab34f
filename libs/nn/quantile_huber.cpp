#include "nn/quantile_huber.h"

#include <cassert>
#include <cmath>

#include "nn/simd_clones.h"

namespace rdip::nn {

namespace {

// One batch column: for every target t_j and every pred row r, accumulate the weighted Huber
// loss and its derivative with respect to delta into per-row accumulators. The inner loop runs
// over rows, so it vectorises without reassociating any sum.
// kAbs: also accumulate |delta| per row (the TD error of prioritized replay).
template <bool kAbs, class S>
[[gnu::always_inline]] inline void column_kernel(const S* __restrict pred, const S* __restrict target,
                          const S* __restrict tau, S* __restrict loss, S* __restrict grad,
                          S* __restrict abs_sum, std::ptrdiff_t rows, std::ptrdiff_t k) {
  for (std::ptrdiff_t r = 0; r < rows; ++r) loss[r] = grad[r] = S(0);
  if constexpr (kAbs) {
    for (std::ptrdiff_t r = 0; r < rows; ++r) abs_sum[r] = S(0);
  }
  for (std::ptrdiff_t j = 0; j < k; ++j) {
    const S t = target[j];
#pragma omp simd
    for (std::ptrdiff_t r = 0; r < rows; ++r) {
      const S d = t - pred[r];
      const S ad = std::abs(d);
      const S w = d < S(0) ? S(1) - tau[r] : tau[r];
      const S h = ad > S(1) ? ad - S(0.5) : S(0.5) * d * d;
      const S dh = std::min(std::max(d, S(-1)), S(1));  // huber'(d)
      loss[r] += w * h;
      grad[r] += w * dh;
      if constexpr (kAbs) abs_sum[r] += ad;
    }
  }
}

RDIP_NN_CLONES void column_kernel_f32(const float* pred, const float* target, const float* tau,
                                      float* loss, float* grad, std::ptrdiff_t rows,
                                      std::ptrdiff_t k) {
  column_kernel<false>(pred, target, tau, loss, grad, static_cast<float*>(nullptr), rows, k);
}
RDIP_NN_CLONES void column_kernel_f64(const double* pred, const double* target,
                                      const double* tau, double* loss, double* grad,
                                      std::ptrdiff_t rows, std::ptrdiff_t k) {
  column_kernel<false>(pred, target, tau, loss, grad, static_cast<double*>(nullptr), rows, k);
}
RDIP_NN_CLONES void column_abs_kernel_f32(const float* pred, const float* target, const float* tau,
                                          float* loss, float* grad, float* abs_sum,
                                          std::ptrdiff_t rows, std::ptrdiff_t k) {
  column_kernel<true>(pred, target, tau, loss, grad, abs_sum, rows, k);
}
RDIP_NN_CLONES void column_abs_kernel_f64(const double* pred, const double* target,
                                          const double* tau, double* loss, double* grad,
                                          double* abs_sum, std::ptrdiff_t rows, std::ptrdiff_t k) {
  column_kernel<true>(pred, target, tau, loss, grad, abs_sum, rows, k);
}
inline void column(const float* p, const float* t, const float* tau, float* l, float* g,
                   std::ptrdiff_t rows, std::ptrdiff_t k) {
  column_kernel_f32(p, t, tau, l, g, rows, k);
}
inline void column(const double* p, const double* t, const double* tau, double* l, double* g,
                   std::ptrdiff_t rows, std::ptrdiff_t k) {
  column_kernel_f64(p, t, tau, l, g, rows, k);
}
inline void column_abs(const float* p, const float* t, const float* tau, float* l, float* g, float* a,
                       std::ptrdiff_t rows, std::ptrdiff_t k) {
  column_abs_kernel_f32(p, t, tau, l, g, a, rows, k);
}
inline void column_abs(const double* p, const double* t, const double* tau, double* l, double* g, double* a,
                       std::ptrdiff_t rows, std::ptrdiff_t k) {
  column_abs_kernel_f64(p, t, tau, l, g, a, rows, k);
}

double denominator(const QuantileHuberOptions& o, Index batch, Index k) {
  const double per_column = o.sum_over_quantiles ? static_cast<double>(o.n_critics * k)
                                                 : static_cast<double>(o.n_critics * o.n_quantiles * k);
  return per_column * static_cast<double>(batch);
}

}  // namespace

template <class S>
QuantileHuberLoss<S>::QuantileHuberLoss(QuantileHuberOptions options)
    : options_(options),
      tau_(options.n_critics * options.n_quantiles),
      row_loss_(options.n_critics * options.n_quantiles),
      row_grad_(options.n_critics * options.n_quantiles),
      row_abs_(options.n_critics * options.n_quantiles) {
  const Index m = options.n_quantiles;
  for (Index r = 0; r < tau_.size(); ++r) {
    tau_(r) = static_cast<S>((static_cast<double>(r % m) + 0.5) / static_cast<double>(m));
  }
}

template <class S>
double QuantileHuberLoss<S>::evaluate(const ConstMatrixRef<S>& pred,
                                      const ConstMatrixRef<S>& target, MatrixRef<S> d_pred) {
  const Index rows = tau_.size(), batch = pred.cols(), k = target.rows();
  assert(pred.rows() == rows && target.cols() == batch);
  assert(d_pred.rows() == rows && d_pred.cols() == batch);
  const double denom = denominator(options_, batch, k);
  const S grad_scale = static_cast<S>(-1.0 / denom);  // d delta / d pred = -1
  double total = 0;
  for (Index b = 0; b < batch; ++b) {
    column(pred.col(b).data(), target.col(b).data(), tau_.data(), row_loss_.data(),
           row_grad_.data(), rows, k);
    d_pred.col(b) = grad_scale * row_grad_;
    total += row_loss_.template cast<double>().sum();
  }
  return total / denom;
}

template <class S>
double QuantileHuberLoss<S>::evaluate_weighted(const ConstMatrixRef<S>& pred, const ConstMatrixRef<S>& target,
                                               const S* weights, MatrixRef<S> d_pred, S* abs_delta) {
  const Index rows = tau_.size(), batch = pred.cols(), k = target.rows();
  assert(pred.rows() == rows && target.cols() == batch);
  assert(d_pred.rows() == rows && d_pred.cols() == batch);
  const double denom = denominator(options_, batch, k);
  const S grad_scale = static_cast<S>(-1.0 / denom);
  const double pairs = static_cast<double>(rows) * static_cast<double>(k);
  double total = 0;
  for (Index b = 0; b < batch; ++b) {
    if (abs_delta != nullptr) {
      column_abs(pred.col(b).data(), target.col(b).data(), tau_.data(), row_loss_.data(), row_grad_.data(),
                 row_abs_.data(), rows, k);
      abs_delta[b] = static_cast<S>(row_abs_.template cast<double>().sum() / pairs);
    } else {
      column(pred.col(b).data(), target.col(b).data(), tau_.data(), row_loss_.data(), row_grad_.data(), rows, k);
    }
    // With w = 1 both products are exact: the same bits as evaluate().
    const S w = weights != nullptr ? weights[b] : S(1);
    d_pred.col(b) = (grad_scale * w) * row_grad_;
    total += static_cast<double>(w) * row_loss_.template cast<double>().sum();
  }
  return total / denom;
}

template <class S>
double QuantileHuberLoss<S>::evaluate(const ConstMatrixRef<S>& pred,
                                      const ConstMatrixRef<S>& target) {
  const Index rows = tau_.size(), batch = pred.cols(), k = target.rows();
  assert(pred.rows() == rows && target.cols() == batch);
  double total = 0;
  for (Index b = 0; b < batch; ++b) {
    column(pred.col(b).data(), target.col(b).data(), tau_.data(), row_loss_.data(),
           row_grad_.data(), rows, k);
    total += row_loss_.template cast<double>().sum();
  }
  return total / denominator(options_, batch, k);
}

template <class S>
double QuantileHuberLoss<S>::reference(const QuantileHuberOptions& o,
                                       const ConstMatrixRef<S>& pred,
                                       const ConstMatrixRef<S>& target, Matrix<double>* d_pred,
                                       const S* weights, Vector<double>* abs_delta) {
  const Index m = o.n_quantiles, rows = o.n_critics * m, batch = pred.cols(), k = target.rows();
  const double denom = denominator(o, batch, k);
  if (d_pred != nullptr) d_pred->setZero(rows, batch);
  if (abs_delta != nullptr) abs_delta->setZero(batch);
  double total = 0;
  for (Index b = 0; b < batch; ++b) {
    const double wb = weights != nullptr ? static_cast<double>(weights[b]) : 1.0;
    for (Index r = 0; r < rows; ++r) {
      const double tau = (static_cast<double>(r % m) + 0.5) / static_cast<double>(m);
      for (Index j = 0; j < k; ++j) {
        const double d = static_cast<double>(target(j, b)) - static_cast<double>(pred(r, b));
        const double w = std::abs(tau - (d < 0 ? 1.0 : 0.0));
        const double huber = std::abs(d) > 1 ? std::abs(d) - 0.5 : 0.5 * d * d;
        const double dhuber = std::abs(d) > 1 ? (d > 0 ? 1.0 : -1.0) : d;
        total += wb * w * huber;
        if (d_pred != nullptr) (*d_pred)(r, b) -= wb * w * dhuber / denom;
        if (abs_delta != nullptr) (*abs_delta)(b) += std::abs(d) / static_cast<double>(rows * k);
      }
    }
  }
  return total / denom;
}

template class QuantileHuberLoss<float>;
template class QuantileHuberLoss<double>;

}  // namespace rdip::nn
