// A fully connected layer y = W x + b (PyTorch's nn.Linear), W out x in, b out.
//
// A Linear owns nothing: it is a view of parameters and gradients that live in a caller's
// buffers (an Mlp's contiguous ones), laid out as W in column-major order followed by b,
// num_params(in, out) values each. Both buffers must outlive the Linear. forward and
// backward_input are const and may run concurrently on distinct outputs; backward_params writes
// the gradient buffer.
#pragma once

#include "core/rng.h"
#include "nn/gemm.h"
#include "nn/types.h"

namespace rdip::nn {

template <class S>
class Linear {
 public:
  Linear(Index in, Index out, S* params, S* grads)
      : in_(in), out_(out), params_(params), grads_(grads) {}

  static Index num_params(Index in, Index out) { return out * in + out; }

  Index in() const { return in_; }
  Index out() const { return out_; }

  MatrixMap<S> weight() { return {params_, out_, in_}; }
  ConstMatrixMap<S> weight() const { return {params_, out_, in_}; }
  VectorMap<S> bias() { return {params_ + out_ * in_, out_}; }
  ConstVectorMap<S> bias() const { return {params_ + out_ * in_, out_}; }
  MatrixMap<S> weight_grad() { return {grads_, out_, in_}; }
  VectorMap<S> bias_grad() { return {grads_ + out_ * in_, out_}; }

  // PyTorch's default nn.Linear initialisation (kaiming_uniform_ with a = sqrt(5), which
  // reduces to U(-1/sqrt(in), 1/sqrt(in)), and the same bound for the bias). Draws W in storage
  // order, then b. Same generator state, same parameters.
  void init_pytorch_default(Rng& rng);

  // y = W x + b 1^T for x: in x B, y: out x B.
  void forward(const ConstMatrixRef<S>& x, MatrixRef<S> y) const;

  // dW = dy x^T and db = dy 1 (or += with Accumulate::kYes) for the forward input x and the
  // gradient dy (out x B) of a scalar loss with respect to y.
  void backward_params(const ConstMatrixRef<S>& x, const ConstMatrixRef<S>& dy,
                       Accumulate accumulate = Accumulate::kNo);

  // dx = W^T dy (in x B).
  void backward_input(const ConstMatrixRef<S>& dy, MatrixRef<S> dx) const;

 private:
  Index in_, out_;
  S* params_;
  S* grads_;
};

extern template class Linear<float>;
extern template class Linear<double>;

}  // namespace rdip::nn
