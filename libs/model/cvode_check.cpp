#include "model/cvode_check.h"

#include <algorithm>
#include <cmath>

namespace rdip::model {

Result<DivergenceReport> cvode_check(const Coefficients& h, const State& x0,
                                     const InputSignal& input, double duration,
                                     const DivergenceOptions& o) {
  if (!(o.angle_threshold > 0) || !(o.rate_threshold > 0))
    return Error{"cvode_check: thresholds must be > 0"};
  SimOptions sim;
  sim.dt = o.dt;
  sim.sample = o.sample;
  sim.duration = duration;
  sim.cvode = o.cvode;
  sim.integrator = Integrator::kRk4;
  auto rk4 = simulate(h, x0, input, sim);
  if (!rk4) return Error{"cvode_check: " + rk4.message()};
  sim.integrator = Integrator::kCvode;
  auto ref = simulate(h, x0, input, sim);
  if (!ref) return Error{"cvode_check: " + ref.message()};

  DivergenceReport r;
  r.duration = duration;
  r.samples = static_cast<int>(rk4->size());
  for (std::size_t i = 0; i < rk4->size(); ++i) {
    const State& a = (*rk4)[i].x;
    const State& b = (*ref)[i].x;
    // Angles compared unwrapped: a full turn of difference is a real divergence.
    // A NaN compares as +inf so that it always counts as exceeding.
    auto err = [](double p, double q) { const double e = std::abs(p - q); return std::isnan(e) ? INFINITY : e; };
    const double ea = std::max({err(a.theta, b.theta), err(a.alpha, b.alpha), err(a.beta, b.beta)});
    const double er = std::max({err(a.dtheta, b.dtheta), err(a.dalpha, b.dalpha), err(a.dbeta, b.dbeta)});
    r.max_angle_error = std::max(r.max_angle_error, ea);
    r.max_rate_error = std::max(r.max_rate_error, er);
    if (!r.exceeded && (ea > o.angle_threshold || er > o.rate_threshold)) {
      r.exceeded = true;
      r.time_to_exceed = (*rk4)[i].t;
    }
  }
  return r;
}

}  // namespace rdip::model
