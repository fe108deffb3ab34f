#include "nn/linear.h"

#include <cmath>

namespace rdip::nn {

template <class S>
void Linear<S>::init_pytorch_default(Rng& rng) {
  const double bound = 1.0 / std::sqrt(static_cast<double>(in_));
  for (Index i = 0; i < num_params(in_, out_); ++i) {
    params_[i] = static_cast<S>(rng.uniform(-bound, bound));
  }
}

template <class S>
void Linear<S>::forward(const ConstMatrixRef<S>& x, MatrixRef<S> y) const {
  // Seeding y with the bias and accumulating the product saves a second pass over y.
  y.colwise() = bias();
  matmul<S>(weight(), Transpose::kNo, x, Transpose::kNo, y, Accumulate::kYes);
}

template <class S>
void Linear<S>::backward_params(const ConstMatrixRef<S>& x, const ConstMatrixRef<S>& dy,
                                Accumulate accumulate) {
  matmul<S>(dy, Transpose::kNo, x, Transpose::kYes, weight_grad(), accumulate);
  // Column by column: vectorised adds down each column (Eigen's rowwise().sum() on a
  // column-major matrix runs ~3x slower).
  VectorMap<S> db = bias_grad();
  if (accumulate == Accumulate::kNo) db.setZero();
  for (Index j = 0; j < dy.cols(); ++j) db += dy.col(j);
}

template <class S>
void Linear<S>::backward_input(const ConstMatrixRef<S>& dy, MatrixRef<S> dx) const {
  matmul<S>(weight(), Transpose::kYes, dy, Transpose::kNo, dx);
}

template class Linear<float>;
template class Linear<double>;

}  // namespace rdip::nn
