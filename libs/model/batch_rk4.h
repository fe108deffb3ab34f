// RK4 over many independent RDIPs at once, in structure-of-arrays layout so the state of
// consecutive systems sits in SIMD lanes. The fast kernel uses FastTrig and is compiled for
// several instruction sets, picked at run time (baseline x86-64, AVX2, AVX-512), so the portable
// build is fast too. rk4_steps_reference is the plain kernel (std::sin) it is tested against.
// Not thread-safe on a shared batch; disjoint batches may run on separate threads.
#pragma once

#include <cstddef>
#include <vector>

#include "model/dynamics.h"

namespace rdip::model {

struct StateBatch {
  std::vector<double> theta, alpha, beta, dtheta, dalpha, dbeta;

  explicit StateBatch(std::size_t n = 0) { resize(n); }
  void resize(std::size_t n) {
    for (auto* v : {&theta, &alpha, &beta, &dtheta, &dalpha, &dbeta}) v->assign(n, 0.0);
  }
  std::size_t size() const { return theta.size(); }
  State get(std::size_t i) const {
    return {theta[i], alpha[i], beta[i], dtheta[i], dalpha[i], dbeta[i]};
  }
  void set(std::size_t i, const State& x) {
    theta[i] = x.theta, alpha[i] = x.alpha, beta[i] = x.beta;
    dtheta[i] = x.dtheta, dalpha[i] = x.dalpha, dbeta[i] = x.dbeta;
  }
};

// `steps` RK4 steps of dt for every system i, with input u[i] held throughout.
void rk4_steps(const Coefficients& h, StateBatch& x, const double* u, int steps, double dt);
void rk4_steps_reference(const Coefficients& h, StateBatch& x, const double* u, int steps,
                         double dt);

}  // namespace rdip::model
