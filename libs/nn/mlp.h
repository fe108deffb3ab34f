// A multilayer perceptron Linear-ReLU-...-Linear (no activation after the last layer), the
// critic and actor trunks of TQC, with a hand-written backward pass.
//
// Memory. All parameters live in one contiguous buffer and all gradients in another of the same
// layout: layer after layer, W (out x in, column-major) then b. Adam, Polyak averaging and
// checkpoints are therefore single loops over params() / grads(), and layer(l) views into them.
// Activations live in an MlpWorkspace sized for a maximum batch: forward and backward reuse it
// and never allocate unless a call brings a larger batch than any before (the workspace then
// grows once). Every Mlp owns a default workspace; pass another one to keep the activations of
// several forward passes alive at once (the actor on obs and on next_obs, say).
//
// Contract: backward(dy, ws) uses the activations of the latest forward(x, ws) and dy must have
// that forward's batch size. The views forward and backward return point into the workspace and
// stay valid until its next forward/backward. Not thread-safe on one Mlp; forward through a
// const Mlp with distinct workspaces is safe from several threads.
#pragma once

#include <iosfwd>
#include <string_view>
#include <vector>

#include "core/result.h"
#include "core/rng.h"
#include "nn/linear.h"
#include "nn/types.h"

namespace rdip::nn {

struct MlpShape {
  Index input = 0;
  std::vector<Index> hidden;  // e.g. {256, 256}
  Index output = 0;

  // Every problem, in words, naming the field; empty when valid.
  Status validate() const;
  // input, hidden..., output.
  std::vector<Index> dims() const;
  Index num_params() const;
  friend bool operator==(const MlpShape&, const MlpShape&) = default;
};

// What backward does with the parameter gradients.
enum class ParamGrad {
  kOverwrite,   // grads() = dL/dparams
  kAccumulate,  // grads() += dL/dparams
  kSkip,        // leave grads() alone (backpropagating to the input through a frozen net)
};
enum class InputGrad { kSkip, kCompute };

template <class S>
class MlpWorkspace {
 public:
  MlpWorkspace() = default;
  MlpWorkspace(const MlpShape& shape, Index max_batch);

  Index capacity() const { return capacity_; }
  Index batch() const { return batch_; }

 private:
  template <class>
  friend class Mlp;
  void reserve(Index batch);  // grows, never shrinks

  std::vector<Index> dims_;
  Index capacity_ = 0;
  Index batch_ = 0;
  std::vector<Matrix<S>> acts_;  // acts_[0] input copy, acts_[l] output of layer l (post-ReLU)
  Matrix<S> grad_a_, grad_b_;    // ping-pong dL/d(activation), max hidden dim x capacity
  Matrix<S> grad_input_;         // dL/dx, input x capacity
};

template <class S>
class Mlp {
 public:
  // Precondition: shape.validate() is ok (asserted). Parameters start at zero; call
  // init_pytorch_default. max_batch sizes the default workspace.
  explicit Mlp(const MlpShape& shape, Index max_batch = 256);
  Mlp(const Mlp& other);
  Mlp& operator=(const Mlp& other);
  Mlp(Mlp&& other) noexcept;
  Mlp& operator=(Mlp&& other) noexcept;
  ~Mlp() = default;

  const MlpShape& shape() const { return shape_; }
  Index num_layers() const { return static_cast<Index>(layers_.size()); }
  Index num_params() const { return params_.size(); }
  Linear<S>& layer(Index l) { return layers_[static_cast<std::size_t>(l)]; }
  const Linear<S>& layer(Index l) const { return layers_[static_cast<std::size_t>(l)]; }

  VectorRef<S> params() { return params_; }
  ConstVectorRef<S> params() const { return params_; }
  VectorRef<S> grads() { return grads_; }
  ConstVectorRef<S> grads() const { return grads_; }
  void zero_grads() { grads_.setZero(); }

  // Layer by layer in order (see Linear::init_pytorch_default).
  void init_pytorch_default(Rng& rng);

  // x: input x B. Returns y: output x B.
  ConstMatrixMap<S> forward(const ConstMatrixRef<S>& x) { return forward(x, ws_); }
  ConstMatrixMap<S> forward(const ConstMatrixRef<S>& x, MlpWorkspace<S>& ws) const;

  // dy: output x B, the gradient of a scalar loss with respect to the latest forward's output.
  // Returns dL/dx (input x B) with InputGrad::kCompute, an empty view otherwise.
  ConstMatrixMap<S> backward(const ConstMatrixRef<S>& dy, ParamGrad param_grad = ParamGrad::kOverwrite,
                             InputGrad input_grad = InputGrad::kSkip) {
    return backward(dy, ws_, param_grad, input_grad);
  }
  ConstMatrixMap<S> backward(const ConstMatrixRef<S>& dy, MlpWorkspace<S>& ws,
                             ParamGrad param_grad = ParamGrad::kOverwrite,
                             InputGrad input_grad = InputGrad::kSkip);

  MlpWorkspace<S>& workspace() { return ws_; }

  // Records "<name>.dims" (int64) and "<name>.params" (see serialize.h). load_params fails,
  // leaving the parameters unchanged, when the stored dims differ from shape().dims().
  Status save_params(std::ostream& out, std::string_view name = "mlp") const;
  Status load_params(std::istream& in, std::string_view name = "mlp");

 private:
  void bind_layers();

  MlpShape shape_;
  std::vector<Index> dims_;  // shape_.dims(), kept to compare workspaces without allocating
  Vector<S> params_, grads_;
  std::vector<Linear<S>> layers_;  // views into params_ / grads_
  MlpWorkspace<S> ws_;
};

extern template class MlpWorkspace<float>;
extern template class MlpWorkspace<double>;
extern template class Mlp<float>;
extern template class Mlp<double>;

}  // namespace rdip::nn
