#include "nn/mlp.h"

#include <algorithm>
#include <cassert>
#include <string>

#include "nn/relu.h"
#include "nn/serialize.h"

namespace rdip::nn {

namespace {
constexpr Index kMaxDim = 1 << 16;
}

Status MlpShape::validate() const {
  std::string problems;
  auto check = [&](const std::string& field, Index v) {
    if (v < 1 || v > kMaxDim) {
      if (!problems.empty()) problems += "; ";
      problems += field;
      problems += " = " + std::to_string(v) + " is outside [1, " + std::to_string(kMaxDim) + "]";
    }
  };
  check("input", input);
  for (std::size_t i = 0; i < hidden.size(); ++i) check("hidden[" + std::to_string(i) + "]", hidden[i]);
  check("output", output);
  if (!problems.empty()) return Error{"MlpShape: " + problems};
  return Status::Ok();
}

std::vector<Index> MlpShape::dims() const {
  std::vector<Index> d{input};
  d.insert(d.end(), hidden.begin(), hidden.end());
  d.push_back(output);
  return d;
}

Index MlpShape::num_params() const {
  const auto d = dims();
  Index n = 0;
  for (std::size_t l = 0; l + 1 < d.size(); ++l) n += Linear<double>::num_params(d[l], d[l + 1]);
  return n;
}

template <class S>
MlpWorkspace<S>::MlpWorkspace(const MlpShape& shape, Index max_batch) : dims_(shape.dims()) {
  reserve(max_batch);
}

template <class S>
void MlpWorkspace<S>::reserve(Index batch) {
  if (batch <= capacity_ && !acts_.empty()) return;
  capacity_ = std::max(batch, capacity_);
  Index max_hidden = 0;
  for (std::size_t l = 1; l + 1 < dims_.size(); ++l) max_hidden = std::max(max_hidden, dims_[l]);
  acts_.resize(dims_.size());
  for (std::size_t l = 0; l < dims_.size(); ++l) acts_[l].resize(dims_[l], capacity_);
  grad_a_.resize(max_hidden, capacity_);
  grad_b_.resize(max_hidden, capacity_);
  grad_input_.resize(dims_.front(), capacity_);
}

template <class S>
Mlp<S>::Mlp(const MlpShape& shape, Index max_batch)
    : shape_(shape),
      dims_(shape.dims()),
      params_(Vector<S>::Zero(shape.num_params())),
      grads_(Vector<S>::Zero(shape.num_params())),
      ws_(shape, max_batch) {
  assert(shape.validate().ok());
  bind_layers();
}

template <class S>
Mlp<S>::Mlp(const Mlp& other)
    : shape_(other.shape_),
      dims_(other.dims_),
      params_(other.params_),
      grads_(other.grads_),
      ws_(other.ws_) {
  bind_layers();
}

template <class S>
Mlp<S>& Mlp<S>::operator=(const Mlp& other) {
  if (this != &other) {
    shape_ = other.shape_;
    dims_ = other.dims_;
    params_ = other.params_;
    grads_ = other.grads_;
    ws_ = other.ws_;
    bind_layers();
  }
  return *this;
}

template <class S>
Mlp<S>::Mlp(Mlp&& other) noexcept
    : shape_(std::move(other.shape_)),
      dims_(std::move(other.dims_)),
      params_(std::move(other.params_)),
      grads_(std::move(other.grads_)),
      ws_(std::move(other.ws_)) {
  bind_layers();
  other.layers_.clear();
}

template <class S>
Mlp<S>& Mlp<S>::operator=(Mlp&& other) noexcept {
  if (this != &other) {
    shape_ = std::move(other.shape_);
    dims_ = std::move(other.dims_);
    params_ = std::move(other.params_);
    grads_ = std::move(other.grads_);
    ws_ = std::move(other.ws_);
    bind_layers();
    other.layers_.clear();
  }
  return *this;
}

template <class S>
void Mlp<S>::bind_layers() {
  layers_.clear();
  const auto& d = dims_;
  Index offset = 0;
  for (std::size_t l = 0; l + 1 < d.size(); ++l) {
    layers_.emplace_back(d[l], d[l + 1], params_.data() + offset, grads_.data() + offset);
    offset += Linear<S>::num_params(d[l], d[l + 1]);
  }
}

template <class S>
void Mlp<S>::init_pytorch_default(Rng& rng) {
  for (auto& layer : layers_) layer.init_pytorch_default(rng);
}

template <class S>
ConstMatrixMap<S> Mlp<S>::forward(const ConstMatrixRef<S>& x, MlpWorkspace<S>& ws) const {
  const Index batch = x.cols();
  assert(x.rows() == shape_.input);
  if (ws.dims_ != dims_) ws = MlpWorkspace<S>(shape_, batch);
  ws.reserve(batch);
  ws.batch_ = batch;
  MatrixMap<S>(ws.acts_[0].data(), shape_.input, batch) = x;
  const auto n = layers_.size();
  for (std::size_t l = 0; l < n; ++l) {
    const Linear<S>& layer = layers_[l];
    MatrixMap<S> y(ws.acts_[l + 1].data(), layer.out(), batch);
    layer.forward(ConstMatrixMap<S>(ws.acts_[l].data(), layer.in(), batch), y);
    if (l + 1 < n) relu_forward<S>(y);
  }
  return {ws.acts_[n].data(), shape_.output, batch};
}

template <class S>
ConstMatrixMap<S> Mlp<S>::backward(const ConstMatrixRef<S>& dy, MlpWorkspace<S>& ws,
                                   ParamGrad param_grad, InputGrad input_grad) {
  const Index batch = ws.batch_;
  assert(dy.rows() == shape_.output && dy.cols() == batch);
  if (param_grad == ParamGrad::kSkip && input_grad == InputGrad::kSkip) return {nullptr, 0, 0};
  using StridedMap = Eigen::Map<const Matrix<S>, 0, Eigen::OuterStride<>>;
  const Accumulate acc =
      param_grad == ParamGrad::kAccumulate ? Accumulate::kYes : Accumulate::kNo;
  Matrix<S>* ping_pong[2] = {&ws.grad_a_, &ws.grad_b_};
  int next = 0;
  // g: dL/d(output of layer l), walking from the last layer down.
  const S* g = dy.data();
  Index g_stride = dy.outerStride();
  for (Index l = num_layers() - 1; l >= 0; --l) {
    Linear<S>& layer = layers_[static_cast<std::size_t>(l)];
    const StridedMap g_map(g, layer.out(), batch, Eigen::OuterStride<>(g_stride));
    const ConstMatrixMap<S> x(ws.acts_[static_cast<std::size_t>(l)].data(), layer.in(), batch);
    if (param_grad != ParamGrad::kSkip) layer.backward_params(x, g_map, acc);
    if (l == 0) {
      if (input_grad == InputGrad::kSkip) break;
      MatrixMap<S> dx(ws.grad_input_.data(), layer.in(), batch);
      layer.backward_input(g_map, dx);
      return {ws.grad_input_.data(), layer.in(), batch};
    }
    MatrixMap<S> gx(ping_pong[next]->data(), layer.in(), batch);
    layer.backward_input(g_map, gx);
    relu_backward<S>(x, gx);  // x is the ReLU output of layer l - 1
    g = gx.data();
    g_stride = layer.in();
    next ^= 1;
  }
  return {nullptr, 0, 0};
}

template <class S>
Status Mlp<S>::save_params(std::ostream& out, std::string_view name) const {
  const auto d = shape_.dims();
  const std::vector<std::int64_t> dims(d.begin(), d.end());
  const std::string n(name);
  if (Status s = write_record<std::int64_t>(out, n + ".dims", dims.data(),
                                            static_cast<Index>(dims.size()));
      !s) {
    return s;
  }
  return write_record<S>(out, n + ".params", params_.data(), params_.size());
}

template <class S>
Status Mlp<S>::load_params(std::istream& in, std::string_view name) {
  const std::string n(name);
  auto dims = read_int64_record(in, n + ".dims", 64);
  if (!dims) return dims.status();
  const auto d = shape_.dims();
  bool same = dims->size() == static_cast<Index>(d.size());
  for (Index i = 0; same && i < dims->size(); ++i) same = (*dims)(i) == d[static_cast<std::size_t>(i)];
  if (!same) {
    auto join = [](const auto& values, Index n) {
      std::string s;
      for (Index i = 0; i < n; ++i) {
        if (i > 0) s += ',';
        s += std::to_string(values[static_cast<std::size_t>(i)]);
      }
      return s;
    };
    const std::string stored = join(*dims, dims->size());
    const std::string expected = join(d, static_cast<Index>(d.size()));
    return Error{"record '" + n + ".dims': stored network is [" + stored + "], this one is [" +
                 expected + "]"};
  }
  return read_record<S>(in, n + ".params", params_.data(), params_.size());
}

template class MlpWorkspace<float>;
template class MlpWorkspace<double>;
template class Mlp<float>;
template class Mlp<double>;

}  // namespace rdip::nn
