#include "model/batch_rk4.h"

#include "model/fast_trig.h"

namespace rdip::model {

namespace {

// The coefficients of lane i: one set for the whole batch, or each lane's own (read from
// restrict-qualified arrays so that the lane loop still vectorises).
struct SharedCoefficients {
  const Coefficients& h;
  const Coefficients& operator()(std::size_t) const { return h; }
};
struct LaneCoefficients {
  const double *__restrict h1, *__restrict h2, *__restrict h3, *__restrict h4, *__restrict h5,
      *__restrict h6, *__restrict h7, *__restrict h8, *__restrict h9, *__restrict c1, *__restrict c2;
  bool printed_d2;
  explicit LaneCoefficients(const CoefficientBatch& b)
      : h1(b.h1.data()), h2(b.h2.data()), h3(b.h3.data()), h4(b.h4.data()), h5(b.h5.data()),
        h6(b.h6.data()), h7(b.h7.data()), h8(b.h8.data()), h9(b.h9.data()), c1(b.c1.data()),
        c2(b.c2.data()), printed_d2(b.printed_d2) {}
  Coefficients operator()(std::size_t i) const {
    return {h1[i], h2[i], h3[i], h4[i], h5[i], h6[i], h7[i], h8[i], h9[i], c1[i], c2[i], printed_d2};
  }
};

template <class Trig, class LaneH>
inline void rk4_lanes(const LaneH& h, double* __restrict th, double* __restrict al,
                      double* __restrict be, double* __restrict dth, double* __restrict dal,
                      double* __restrict dbe, const double* __restrict u, std::size_t n,
                      int steps, double dt) {
  for (int s = 0; s < steps; ++s) {
#pragma omp simd
    for (std::size_t i = 0; i < n; ++i) {
      const State x{th[i], al[i], be[i], dth[i], dal[i], dbe[i]};
      const State y = rk4_step<double, Trig>(h(i), x, u[i], dt);
      th[i] = y.theta, al[i] = y.alpha, be[i] = y.beta;
      dth[i] = y.dtheta, dal[i] = y.dalpha, dbe[i] = y.dbeta;
    }
  }
}

template <class LaneH>
void rk4_reference(const LaneH& h, StateBatch& x, const double* u, int steps, double dt) {
  for (std::size_t i = 0; i < x.size(); ++i) {
    State s = x.get(i);
    for (int k = 0; k < steps; ++k) s = rk4_step(h(i), s, u[i], dt);
    x.set(i, s);
  }
}

}  // namespace

// One clone per instruction set, chosen at load time; `flatten` inlines the whole kernel into
// each clone so that every one is vectorised for its own width.
#if defined(__x86_64__) && !defined(__AVX2__)
__attribute__((target_clones("default", "arch=x86-64-v3", "arch=x86-64-v4"), flatten))
#endif
void rk4_steps(const Coefficients& h, StateBatch& x, const double* u, int steps, double dt) {
  rk4_lanes<FastTrig>(SharedCoefficients{h}, x.theta.data(), x.alpha.data(), x.beta.data(),
                      x.dtheta.data(), x.dalpha.data(), x.dbeta.data(), u, x.size(), steps, dt);
}

#if defined(__x86_64__) && !defined(__AVX2__)
__attribute__((target_clones("default", "arch=x86-64-v3", "arch=x86-64-v4"), flatten))
#endif
void rk4_steps(const CoefficientBatch& h, StateBatch& x, const double* u, int steps, double dt) {
  rk4_lanes<FastTrig>(LaneCoefficients(h), x.theta.data(), x.alpha.data(), x.beta.data(),
                      x.dtheta.data(), x.dalpha.data(), x.dbeta.data(), u, x.size(), steps, dt);
}

void rk4_steps_reference(const Coefficients& h, StateBatch& x, const double* u, int steps,
                         double dt) {
  rk4_reference(SharedCoefficients{h}, x, u, steps, dt);
}

void rk4_steps_reference(const CoefficientBatch& h, StateBatch& x, const double* u, int steps,
                         double dt) {
  rk4_reference(LaneCoefficients(h), x, u, steps, dt);
}

}  // namespace rdip::model
