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

// Coefficients of Eq. (3) per system, structure of arrays like StateBatch: systems with
// parameters of their own (the environment's per-episode parameter spread). printed_d2 is one
// flag for the batch (a test-only negative control).
struct CoefficientBatch {
  std::vector<double> h1, h2, h3, h4, h5, h6, h7, h8, h9, c1, c2;
  bool printed_d2 = false;

  explicit CoefficientBatch(std::size_t n = 0) { resize(n); }
  void resize(std::size_t n) {
    for (auto* v : {&h1, &h2, &h3, &h4, &h5, &h6, &h7, &h8, &h9, &c1, &c2}) v->assign(n, 0.0);
  }
  std::size_t size() const { return h1.size(); }
  Coefficients get(std::size_t i) const {
    return {h1[i], h2[i], h3[i], h4[i], h5[i], h6[i], h7[i], h8[i], h9[i], c1[i], c2[i], printed_d2};
  }
  void set(std::size_t i, const Coefficients& h) {
    h1[i] = h.h1, h2[i] = h.h2, h3[i] = h.h3, h4[i] = h.h4, h5[i] = h.h5, h6[i] = h.h6;
    h7[i] = h.h7, h8[i] = h.h8, h9[i] = h.h9, c1[i] = h.c1, c2[i] = h.c2;
  }
};

// `steps` RK4 steps of dt for every system i, with input u[i] held throughout; one set of
// coefficients for all, or system i's own (h.size() == x.size()).
void rk4_steps(const Coefficients& h, StateBatch& x, const double* u, int steps, double dt);
void rk4_steps(const CoefficientBatch& h, StateBatch& x, const double* u, int steps, double dt);
void rk4_steps_reference(const Coefficients& h, StateBatch& x, const double* u, int steps,
                         double dt);
void rk4_steps_reference(const CoefficientBatch& h, StateBatch& x, const double* u, int steps,
                         double dt);

}  // namespace rdip::model
