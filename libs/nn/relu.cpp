#include "nn/relu.h"

#include <cassert>

#include "nn/simd_clones.h"

namespace rdip::nn {

namespace {

// Plain loops rather than Eigen expressions: Eigen 3.4 does not vectorise select(), and the
// scalar branches it compiles to mispredict on ReLU masks (measured 30x slower at 256 x 256).
// `z < 0 ? 0 : z` lets a NaN through, as torch.relu does, so a diverging net stays visible.
template <class S>
[[gnu::always_inline]] inline void relu_loop(S* __restrict z, std::ptrdiff_t n) {
#pragma omp simd
  for (std::ptrdiff_t i = 0; i < n; ++i) z[i] = z[i] < S(0) ? S(0) : z[i];
}
template <class S>
[[gnu::always_inline]] inline void mask_loop(const S* __restrict y, S* __restrict g,
                                             std::ptrdiff_t n) {
#pragma omp simd
  for (std::ptrdiff_t i = 0; i < n; ++i) g[i] = y[i] > S(0) ? g[i] : S(0);
}

RDIP_NN_CLONES void relu_f32(float* z, std::ptrdiff_t n) { relu_loop(z, n); }
RDIP_NN_CLONES void relu_f64(double* z, std::ptrdiff_t n) { relu_loop(z, n); }
RDIP_NN_CLONES void mask_f32(const float* y, float* g, std::ptrdiff_t n) { mask_loop(y, g, n); }
RDIP_NN_CLONES void mask_f64(const double* y, double* g, std::ptrdiff_t n) { mask_loop(y, g, n); }
inline void relu_run(float* z, std::ptrdiff_t n) { relu_f32(z, n); }
inline void relu_run(double* z, std::ptrdiff_t n) { relu_f64(z, n); }
inline void mask_run(const float* y, float* g, std::ptrdiff_t n) { mask_f32(y, g, n); }
inline void mask_run(const double* y, double* g, std::ptrdiff_t n) { mask_f64(y, g, n); }

}  // namespace

template <class S>
void relu_forward(MatrixRef<S> z) {
  if (z.outerStride() == z.rows()) {
    relu_run(z.data(), z.size());
  } else {
    for (Index j = 0; j < z.cols(); ++j) relu_run(z.col(j).data(), z.rows());
  }
}

template <class S>
void relu_backward(const ConstMatrixRef<S>& y, MatrixRef<S> dy) {
  assert(y.rows() == dy.rows() && y.cols() == dy.cols());
  if (y.outerStride() == y.rows() && dy.outerStride() == dy.rows()) {
    mask_run(y.data(), dy.data(), dy.size());
  } else {
    for (Index j = 0; j < dy.cols(); ++j) mask_run(y.col(j).data(), dy.col(j).data(), dy.rows());
  }
}

template void relu_forward<float>(MatrixRef<float>);
template void relu_forward<double>(MatrixRef<double>);
template void relu_backward<float>(const ConstMatrixRef<float>&, MatrixRef<float>);
template void relu_backward<double>(const ConstMatrixRef<double>&, MatrixRef<double>);

}  // namespace rdip::nn
