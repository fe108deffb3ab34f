#include "nn/squashed_gaussian.h"

#include <cassert>
#include <cmath>
#include <numbers>

namespace rdip::nn {

template <class S>
SquashedGaussian<S>::SquashedGaussian(Index action_dim, Index max_batch,
                                      SquashedGaussianOptions options)
    : action_dim_(action_dim), options_(options) {
  reserve(max_batch);
}

template <class S>
void SquashedGaussian<S>::reserve(Index batch) {
  if (batch <= action_.cols()) return;
  action_.resize(action_dim_, batch);
  std_noise_.resize(action_dim_, batch);
  in_range_.resize(action_dim_, batch);
  log_prob_.resize(1, batch);
  d_head_.resize(2 * action_dim_, batch);
}

template <class S>
void SquashedGaussian<S>::forward(const ConstMatrixRef<S>& head, const ConstMatrixRef<S>& noise) {
  const Index a_dim = action_dim_, batch = head.cols();
  assert(head.rows() == 2 * a_dim && noise.rows() == a_dim && noise.cols() == batch);
  reserve(batch);
  batch_ = batch;
  const S lo = static_cast<S>(options_.log_std_min), hi = static_cast<S>(options_.log_std_max);
  const S eps = static_cast<S>(options_.epsilon);
  const S half_log_2pi = static_cast<S>(0.5 * std::log(2.0 * std::numbers::pi));
  for (Index j = 0; j < batch; ++j) {
    S lp = 0;
    for (Index i = 0; i < a_dim; ++i) {
      const S raw = head(a_dim + i, j);
      const S log_std = std::min(std::max(raw, lo), hi);
      const S sn = std::exp(log_std) * noise(i, j);
      const S a = std::tanh(head(i, j) + sn);
      action_(i, j) = a;
      std_noise_(i, j) = sn;
      in_range_(i, j) = (raw >= lo && raw <= hi) ? S(1) : S(0);
      const S e = noise(i, j);
      lp += -S(0.5) * e * e - log_std - half_log_2pi - std::log(S(1) - a * a + eps);
    }
    log_prob_(0, j) = lp;
  }
}

template <class S>
ConstMatrixMap<S> SquashedGaussian<S>::backward(const ConstMatrixRef<S>& d_action,
                                                const ConstMatrixRef<S>& d_log_prob) {
  const Index a_dim = action_dim_, batch = batch_;
  assert(d_action.rows() == a_dim && d_action.cols() == batch);
  assert(d_log_prob.rows() == 1 && d_log_prob.cols() == batch);
  const S eps = static_cast<S>(options_.epsilon);
  for (Index j = 0; j < batch; ++j) {
    const S g_lp = d_log_prob(0, j);
    for (Index i = 0; i < a_dim; ++i) {
      const S a = action_(i, j);
      const S one_minus_a2 = S(1) - a * a;  // d tanh(u) / du
      // dL/du: through the action, and through -log(1 - a^2 + eps) of log pi.
      const S d_u = (d_action(i, j) + g_lp * S(2) * a / (one_minus_a2 + eps)) * one_minus_a2;
      d_head_(i, j) = d_u;  // du/dmean = 1; the Gaussian term depends on eps only
      // u depends on log_std through std * eps; log pi through -log_std.
      d_head_(a_dim + i, j) = (d_u * std_noise_(i, j) - g_lp) * in_range_(i, j);
    }
  }
  return {d_head_.data(), 2 * a_dim, batch};
}

template <class S>
void SquashedGaussian<S>::mean_action(const ConstMatrixRef<S>& head, MatrixRef<S> out) {
  assert(head.rows() % 2 == 0 && out.rows() == head.rows() / 2 && out.cols() == head.cols());
  out = head.topRows(head.rows() / 2).array().tanh().matrix();
}

template class SquashedGaussian<float>;
template class SquashedGaussian<double>;

}  // namespace rdip::nn
