// RAII wrapper of a SUNDIALS 6.4 CVODE solver for Eq. (6) with a held input.
// Not thread-safe; one instance per thread. Owns its SUNContext and all SUNDIALS objects.
#pragma once

#include <memory>

#include "core/result.h"
#include "model/simulate.h"

namespace rdip::model {

class CvodeIntegrator {
 public:
  CvodeIntegrator(const Coefficients& h, const CvodeOptions& options);
  ~CvodeIntegrator();
  CvodeIntegrator(const CvodeIntegrator&) = delete;
  CvodeIntegrator& operator=(const CvodeIntegrator&) = delete;

  // (Re)starts the integration at (t, x) with input u: call at t = 0 and at every input jump,
  // so that no step straddles a discontinuity.
  Status restart(double t, const State& x, double u);
  // Integrates to t_out exactly (never beyond: the stop time is set to t_out).
  Status advance(double t_out, State& x);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rdip::model
