// ReLU, in place: the forward overwrites the pre-activation with max(z, 0) (a NaN stays NaN, as
// in PyTorch, so a diverging net stays visible); the backward masks the incoming gradient by
// y > 0, read from the forward's output, so no mask is stored. As in PyTorch, the gradient at
// exactly z = 0 is 0. Never allocates.
#pragma once

#include "nn/types.h"

namespace rdip::nn {

template <class S>
void relu_forward(MatrixRef<S> z);

// dy *= 1{y > 0}, elementwise; y is relu_forward's output, same shape as dy.
template <class S>
void relu_backward(const ConstMatrixRef<S>& y, MatrixRef<S> dy);

extern template void relu_forward<float>(MatrixRef<float>);
extern template void relu_forward<double>(MatrixRef<double>);
extern template void relu_backward<float>(const ConstMatrixRef<float>&, MatrixRef<float>);
extern template void relu_backward<double>(const ConstMatrixRef<double>&, MatrixRef<double>);

}  // namespace rdip::nn
