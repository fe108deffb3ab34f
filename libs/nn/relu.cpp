#include "nn/relu.h"

#include <cassert>

namespace rdip::nn {

template <class S>
void relu_forward(MatrixRef<S> z) {
  z = z.cwiseMax(S(0));
}

template <class S>
void relu_backward(const ConstMatrixRef<S>& y, MatrixRef<S> dy) {
  assert(y.rows() == dy.rows() && y.cols() == dy.cols());
  dy = (y.array() > S(0)).select(dy, S(0));
}

template void relu_forward<float>(MatrixRef<float>);
template void relu_forward<double>(MatrixRef<double>);
template void relu_backward<float>(const ConstMatrixRef<float>&, MatrixRef<float>);
template void relu_backward<double>(const ConstMatrixRef<double>&, MatrixRef<double>);

}  // namespace rdip::nn
