// Adam (Kingma & Ba 2015, Algorithm 1) exactly as PyTorch 1.13's torch.optim.Adam computes it
// (amsgrad, weight_decay and maximize off): with g the gradient and t the step after increment,
//   m = beta1 m + (1 - beta1) g,   v = beta2 v + (1 - beta2) g^2,
//   p -= lr / (1 - beta1^t) * m / (sqrt(v) / sqrt(1 - beta2^t) + eps),
// bias corrections in double, elementwise work in the parameter scalar S. eps is added after the
// bias correction of sqrt(v), as PyTorch does (not the paper's eps-hat).
//
// The whole optimizer state is AdamState: plain data, one moment per parameter in the layout of
// the parameter buffer (an Mlp's params()), so saving it is writing three records. adam_step
// never allocates. Not thread-safe on one state.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <string_view>

#include "core/result.h"
#include "nn/types.h"

namespace rdip::nn {

struct AdamOptions {
  double lr = 1e-3;  // PyTorch's defaults
  double beta1 = 0.9;
  double beta2 = 0.999;
  double eps = 1e-8;

  // Every problem, naming the field and its allowed range; ok when valid.
  Status validate() const;
};

template <class S>
struct AdamState {
  Vector<S> m, v;          // first and second moments, zero at the start
  std::int64_t step = 0;   // updates applied so far

  AdamState() = default;
  explicit AdamState(Index num_params)
      : m(Vector<S>::Zero(num_params)), v(Vector<S>::Zero(num_params)) {}
  Index size() const { return m.size(); }
};

// One update of params from grads (same size as the state; asserted).
template <class S>
void adam_step(const AdamOptions& options, AdamState<S>& state, VectorRef<S> params,
               const ConstVectorRef<S>& grads);

// Records "<name>.m", "<name>.v", "<name>.step". load fails, leaving `state` unchanged, unless the
// stored moments have exactly state.size() elements (size the state for its network first).
template <class S>
Status save_adam_state(std::ostream& out, const AdamState<S>& state,
                       std::string_view name = "adam");
template <class S>
Status load_adam_state(std::istream& in, AdamState<S>& state, std::string_view name = "adam");

}  // namespace rdip::nn
