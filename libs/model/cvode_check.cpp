#include "model/cvode_check.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace rdip::model {

namespace {

double err(double p, double q) {
  const double e = std::abs(p - q);
  return std::isnan(e) ? INFINITY : e;
}
double angle_err(const State& a, const State& b) {
  return std::max({err(a.theta, b.theta), err(a.alpha, b.alpha), err(a.beta, b.beta)});
}
double rate_err(const State& a, const State& b) {
  return std::max({err(a.dtheta, b.dtheta), err(a.dalpha, b.dalpha), err(a.dbeta, b.dbeta)});
}

}  // namespace

Divergence max_divergence(const std::vector<Sample>& a, const std::vector<Sample>& b) {
  Divergence d;
  if (a.size() != b.size()) return {INFINITY, INFINITY};
  for (std::size_t i = 0; i < a.size(); ++i) {
    d.angle = std::max(d.angle, angle_err(a[i].x, b[i].x));
    d.rate = std::max(d.rate, rate_err(a[i].x, b[i].x));
  }
  return d;
}

Result<ReferenceError> estimate_reference_error(const Coefficients& h, const State& x0,
                                                const InputSignal& input, const SimOptions& options,
                                                const std::vector<Sample>& reference, double tighter) {
  if (!(tighter > 1)) return Error{"estimate_reference_error: tighter must be > 1"};
  SimOptions o = options;
  o.integrator = Integrator::kCvode;
  o.cvode.rtol = std::max(options.cvode.rtol / tighter, kTightestRtol);
  o.cvode.atol = options.cvode.atol / tighter;
  auto tight = simulate(h, x0, input, o);
  if (!tight) return Error{"the tighter solve (rtol " + std::to_string(o.cvode.rtol) + "): " + tight.message()};
  return ReferenceError{max_divergence(reference, *tight), o.cvode.rtol, o.cvode.atol};
}

bool reference_judges(const Divergence& reference, const Divergence& found, double judge_ratio) {
  return reference.angle * judge_ratio <= found.angle && reference.rate * judge_ratio <= found.rate;
}

Result<DivergenceReport> cvode_check(const Coefficients& h, const State& x0,
                                     const InputSignal& input, double duration,
                                     const DivergenceOptions& o) {
  if (!(o.angle_threshold > 0) || !(o.rate_threshold > 0))
    return Error{"cvode_check: thresholds must be > 0"};
  if (!(o.judge_ratio >= 1)) return Error{"cvode_check: judge_ratio must be >= 1"};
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
    const double ea = angle_err((*rk4)[i].x, (*ref)[i].x), er = rate_err((*rk4)[i].x, (*ref)[i].x);
    r.max_angle_error = std::max(r.max_angle_error, ea);
    r.max_rate_error = std::max(r.max_rate_error, er);
    if (!r.exceeded && (ea > o.angle_threshold || er > o.rate_threshold)) {
      r.exceeded = true;
      r.time_to_exceed = (*rk4)[i].t;
    }
  }
  if (o.estimate_reference) {
    auto est = estimate_reference_error(h, x0, input, sim, *ref, o.tighter);
    if (!est) return Error{"cvode_check: " + est.message()};
    r.reference_estimated = true;
    r.reference = *est;
    r.reference_judges_rk4 = reference_judges(est->error, {r.max_angle_error, r.max_rate_error}, o.judge_ratio);
  }
  return r;
}

std::string describe(const DivergenceReport& r) {
  char buf[400];
  int n = std::snprintf(buf, sizeof buf, "RK4 vs CVODE over %.6g s: %.3g rad, %.3g rad/s", r.duration,
                        r.max_angle_error, r.max_rate_error);
  if (!r.reference_estimated) {
    std::snprintf(buf + n, sizeof buf - n, "; the reference's own error not estimated");
  } else {
    std::snprintf(buf + n, sizeof buf - n,
                  "; the reference's own error %.3g rad, %.3g rad/s (against rtol %.3g): %s", r.reference.error.angle,
                  r.reference.error.rate, r.reference.rtol,
                  r.reference_judges_rk4 ? "it judges RK4"
                                         : "NOT accurate enough to judge RK4 (its error is not far below RK4's)");
  }
  return buf;
}

}  // namespace rdip::model
