#include "model/batch_rk4.h"

#include "model/fast_trig.h"

namespace rdip::model {

namespace {

template <class Trig>
inline void rk4_lanes(const Coefficients& h, double* __restrict th, double* __restrict al,
                      double* __restrict be, double* __restrict dth, double* __restrict dal,
                      double* __restrict dbe, const double* __restrict u, std::size_t n,
                      int steps, double dt) {
  for (int s = 0; s < steps; ++s) {
#pragma omp simd
    for (std::size_t i = 0; i < n; ++i) {
      const State x{th[i], al[i], be[i], dth[i], dal[i], dbe[i]};
      const State y = rk4_step<double, Trig>(h, x, u[i], dt);
      th[i] = y.theta, al[i] = y.alpha, be[i] = y.beta;
      dth[i] = y.dtheta, dal[i] = y.dalpha, dbe[i] = y.dbeta;
    }
  }
}

}  // namespace

// One clone per instruction set, chosen at load time; `flatten` inlines the whole kernel into
// each clone so that every one is vectorised for its own width.
#if defined(__x86_64__) && !defined(__AVX2__)
__attribute__((target_clones("default", "arch=x86-64-v3", "arch=x86-64-v4"), flatten))
#endif
void rk4_steps(const Coefficients& h, StateBatch& x, const double* u, int steps, double dt) {
  rk4_lanes<FastTrig>(h, x.theta.data(), x.alpha.data(), x.beta.data(), x.dtheta.data(),
                      x.dalpha.data(), x.dbeta.data(), u, x.size(), steps, dt);
}

void rk4_steps_reference(const Coefficients& h, StateBatch& x, const double* u, int steps,
                         double dt) {
  for (std::size_t i = 0; i < x.size(); ++i) {
    State s = x.get(i);
    for (int k = 0; k < steps; ++k) s = rk4_step(h, s, u[i], dt);
    x.set(i, s);
  }
}

}  // namespace rdip::model
