#include "nn/adam.h"
#include "core/format.h"

#include <cassert>
#include <cmath>
#include <string>

#include "nn/serialize.h"
#include "nn/simd_clones.h"

namespace rdip::nn {

Status AdamOptions::validate() const {
  std::string problems;
  auto add = [&](const std::string& p) {
    if (!problems.empty()) problems += "; ";
    problems += p;
  };
  if (!(lr > 0.0 && std::isfinite(lr))) add("lr = " + format_number(lr) + " must be in (0, inf)");
  if (!(beta1 >= 0.0 && beta1 < 1.0)) add("beta1 = " + std::to_string(beta1) + " must be in [0, 1)");
  if (!(beta2 >= 0.0 && beta2 < 1.0)) add("beta2 = " + std::to_string(beta2) + " must be in [0, 1)");
  if (!(eps > 0.0 && std::isfinite(eps))) add("eps = " + std::to_string(eps) + " must be in (0, inf)");
  if (!problems.empty()) return Error{"AdamOptions: " + problems};
  return Status::Ok();
}

namespace {

// The operation order of PyTorch's kernels: mul_ then add_, addcmul_ (v + c*g*g), division of
// sqrt(v) by the correction then add_(eps), addcdiv_ (p + c*m/denom).
template <class S>
[[gnu::always_inline]] inline void adam_loop(S* __restrict p, const S* __restrict g, S* __restrict m, S* __restrict v,
                      std::ptrdiff_t n, S beta1, S one_minus_beta1, S beta2, S one_minus_beta2,
                      S bias_correction2_sqrt, S eps, S neg_step_size) {
#pragma omp simd
  for (std::ptrdiff_t i = 0; i < n; ++i) {
    m[i] = m[i] * beta1 + one_minus_beta1 * g[i];
    v[i] = v[i] * beta2 + one_minus_beta2 * g[i] * g[i];
    const S denom = std::sqrt(v[i]) / bias_correction2_sqrt + eps;
    p[i] = p[i] + neg_step_size * m[i] / denom;
  }
}

RDIP_NN_CLONES void adam_loop_f32(float* p, const float* g, float* m, float* v, std::ptrdiff_t n,
                                  float b1, float omb1, float b2, float omb2, float bc2s,
                                  float eps, float nss) {
  adam_loop(p, g, m, v, n, b1, omb1, b2, omb2, bc2s, eps, nss);
}
RDIP_NN_CLONES void adam_loop_f64(double* p, const double* g, double* m, double* v,
                                  std::ptrdiff_t n, double b1, double omb1, double b2,
                                  double omb2, double bc2s, double eps, double nss) {
  adam_loop(p, g, m, v, n, b1, omb1, b2, omb2, bc2s, eps, nss);
}

inline void adam_loop_dispatch(float* p, const float* g, float* m, float* v, std::ptrdiff_t n,
                               float b1, float omb1, float b2, float omb2, float bc2s, float eps,
                               float nss) {
  adam_loop_f32(p, g, m, v, n, b1, omb1, b2, omb2, bc2s, eps, nss);
}
inline void adam_loop_dispatch(double* p, const double* g, double* m, double* v,
                               std::ptrdiff_t n, double b1, double omb1, double b2, double omb2,
                               double bc2s, double eps, double nss) {
  adam_loop_f64(p, g, m, v, n, b1, omb1, b2, omb2, bc2s, eps, nss);
}

}  // namespace

template <class S>
void adam_step(const AdamOptions& o, AdamState<S>& state, VectorRef<S> params,
               const ConstVectorRef<S>& grads) {
  assert(params.size() == state.size() && grads.size() == state.size());
  state.step += 1;
  const double t = static_cast<double>(state.step);
  const double bias_correction1 = 1.0 - std::pow(o.beta1, t);
  const double bias_correction2 = 1.0 - std::pow(o.beta2, t);
  const double step_size = o.lr / bias_correction1;
  adam_loop_dispatch(params.data(), grads.data(), state.m.data(), state.v.data(), state.size(),
                     static_cast<S>(o.beta1), static_cast<S>(1.0 - o.beta1),
                     static_cast<S>(o.beta2), static_cast<S>(1.0 - o.beta2),
                     static_cast<S>(std::sqrt(bias_correction2)), static_cast<S>(o.eps),
                     static_cast<S>(-step_size));
}

template <class S>
Status save_adam_state(std::ostream& out, const AdamState<S>& state, std::string_view name) {
  const std::string n(name);
  if (Status s = write_record<S>(out, n + ".m", state.m.data(), state.size()); !s) return s;
  if (Status s = write_record<S>(out, n + ".v", state.v.data(), state.size()); !s) return s;
  return write_record<std::int64_t>(out, n + ".step", &state.step, 1);
}

template <class S>
Status load_adam_state(std::istream& in, AdamState<S>& state, std::string_view name) {
  const std::string n(name);
  AdamState<S> loaded(state.size());
  if (Status s = read_record<S>(in, n + ".m", loaded.m.data(), loaded.size()); !s) return s;
  if (Status s = read_record<S>(in, n + ".v", loaded.v.data(), loaded.size()); !s) return s;
  if (Status s = read_record<std::int64_t>(in, n + ".step", &loaded.step, 1); !s) return s;
  if (loaded.step < 0) {
    return Error{"record '" + n + ".step': " + std::to_string(loaded.step) + " is negative"};
  }
  state = std::move(loaded);
  return Status::Ok();
}

template void adam_step<float>(const AdamOptions&, AdamState<float>&, VectorRef<float>,
                               const ConstVectorRef<float>&);
template void adam_step<double>(const AdamOptions&, AdamState<double>&, VectorRef<double>,
                                const ConstVectorRef<double>&);
template Status save_adam_state<float>(std::ostream&, const AdamState<float>&, std::string_view);
template Status save_adam_state<double>(std::ostream&, const AdamState<double>&,
                                        std::string_view);
template Status load_adam_state<float>(std::istream&, AdamState<float>&, std::string_view);
template Status load_adam_state<double>(std::istream&, AdamState<double>&, std::string_view);

}  // namespace rdip::nn
