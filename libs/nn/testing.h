// Helpers shared by the rdip::nn tests (not part of the library's API).
#pragma once

#include <algorithm>
#include <cmath>

#include "core/rng.h"
#include "nn/types.h"

namespace rdip::nn::testing {

template <class S>
Matrix<S> random_matrix(Rng& rng, Index rows, Index cols, double scale = 1.0) {
  Matrix<S> m(rows, cols);
  for (Index k = 0; k < m.size(); ++k) m.data()[k] = static_cast<S>(scale * rng.normal());
  return m;
}

// max |a - b| / max(max |b|, tiny): the error relative to the reference's magnitude.
template <class A, class B>
double normwise_rel_error(const A& a, const B& b) {
  const auto ad = a.template cast<double>().eval();
  const auto bd = b.template cast<double>().eval();
  const double scale = std::max(bd.cwiseAbs().maxCoeff(), 1e-300);
  return (ad - bd).cwiseAbs().maxCoeff() / scale;
}

}  // namespace rdip::nn::testing
