#include "model/simulate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "core/format.h"
#include "model/cvode_integrator.h"

namespace rdip::model {

namespace {

bool finite_state(const State& x) {
  return std::isfinite(x.theta) && std::isfinite(x.alpha) && std::isfinite(x.beta) &&
         std::isfinite(x.dtheta) && std::isfinite(x.dalpha) && std::isfinite(x.dbeta);
}

// The held input as a value per RK4 step: steps[k] covers [k dt, (k+1) dt).
struct StepInput {
  std::vector<long> start_step;  // per segment
  std::vector<double> u;
};

StepInput to_steps(const InputSignal& input, double dt) {
  StepInput s;
  for (const auto& seg : input) {
    s.start_step.push_back(whole_steps(seg.t_start, dt));
    s.u.push_back(seg.u);
  }
  return s;
}

}  // namespace

long whole_steps(double span, double step) {
  if (!(step > 0) || !std::isfinite(span) || span < 0) return -1;
  const double k = std::round(span / step);
  if (std::abs(span - k * step) > 1e-9 * step) return -1;
  return static_cast<long>(k);
}

std::vector<std::string> validate(const SimOptions& o, const InputSignal& input) {
  std::vector<std::string> p;
  if (!(o.dt > 0) || !std::isfinite(o.dt)) p.push_back("dt must be > 0 s, got " + format_number(o.dt));
  if (!(o.duration > 0) || !std::isfinite(o.duration))
    p.push_back("duration must be > 0 s, got " + format_number(o.duration));
  if (!(o.sample > 0) || !std::isfinite(o.sample)) p.push_back("sample must be > 0 s, got " + format_number(o.sample));
  if (!p.empty()) return p;
  if (whole_steps(o.sample, o.dt) < 1)
    p.push_back("sample (" + format_number(o.sample) + " s) must be a multiple of dt (" + format_number(o.dt) + " s)");
  if (whole_steps(o.duration, o.dt) < 1)
    p.push_back("duration (" + format_number(o.duration) + " s) must be a multiple of dt (" + format_number(o.dt) + " s)");
  if (o.integrator == Integrator::kCvode) {
    if (!(o.cvode.rtol > 0)) p.push_back("cvode rtol must be > 0, got " + format_number(o.cvode.rtol));
    if (!(o.cvode.atol > 0)) p.push_back("cvode atol must be > 0, got " + format_number(o.cvode.atol));
    const int top = o.cvode.method == CvodeOptions::Method::kBdf ? 5 : 12;
    if (o.cvode.max_order < 1 || o.cvode.max_order > top)
      p.push_back("cvode max_order must be in [1, " + std::to_string(top) + "], got " + std::to_string(o.cvode.max_order));
    if (o.cvode.max_steps < 1) p.push_back("cvode max_steps must be >= 1");
  }
  if (input.empty()) {
    p.push_back("input is empty: give at least one segment starting at t = 0");
    return p;
  }
  if (input.front().t_start != 0.0)
    p.push_back("input must start at t = 0, first time is " + format_number(input.front().t_start));
  for (std::size_t i = 0; i < input.size(); ++i) {
    const auto& seg = input[i];
    const std::string where = "input row " + std::to_string(i + 1);
    if (!std::isfinite(seg.u)) p.push_back(where + ": u must be finite, got " + format_number(seg.u));
    if (!std::isfinite(seg.t_start)) {
      p.push_back(where + ": time must be finite");
      continue;
    }
    if (i > 0 && !(seg.t_start > input[i - 1].t_start))
      p.push_back(where + ": times must increase, got " + format_number(seg.t_start) + " after " +
                  format_number(input[i - 1].t_start));
    if (whole_steps(seg.t_start, o.dt) < 0)
      p.push_back(where + ": time " + format_number(seg.t_start) + " s is not a multiple of dt (" + format_number(o.dt) + " s)");
  }
  return p;
}

Result<std::vector<Sample>> simulate(const Coefficients& h, const State& x0,
                                     const InputSignal& input, const SimOptions& o) {
  if (auto problems = validate(o, input); !problems.empty()) return Error{problems.front()};
  if (!finite_state(x0)) return Error{"initial state must be finite"};

  const long n_steps = whole_steps(o.duration, o.dt);
  const long per_sample = whole_steps(o.sample, o.dt);
  const StepInput steps = to_steps(input, o.dt);
  std::vector<Sample> out;
  out.reserve(static_cast<std::size_t>(n_steps / per_sample + 1));

  // Segment index holding at step k (monotone walk).
  std::size_t seg = 0;
  auto advance_segment = [&](long k) {
    while (seg + 1 < steps.start_step.size() && steps.start_step[seg + 1] <= k) ++seg;
  };

  State x = x0;
  advance_segment(0);
  out.push_back({0.0, x, steps.u[seg]});

  if (o.integrator == Integrator::kRk4) {
    for (long k = 0; k < n_steps; ++k) {
      advance_segment(k);
      x = rk4_step(h, x, steps.u[seg], o.dt);
      if ((k + 1) % per_sample == 0) {
        advance_segment(k + 1);
        out.push_back({(k + 1) * o.dt, x, steps.u[seg]});
      }
    }
    return out;
  }

  CvodeIntegrator cvode(h, o.cvode);
  if (auto s = cvode.restart(0.0, x, steps.u[seg]); !s) return Error{s.message()};
  // Walk the union of sample times and input jumps, restarting at each jump.
  long k = 0;
  while (k < n_steps) {
    const long next_sample = (k / per_sample + 1) * per_sample;
    const long next_jump = seg + 1 < steps.start_step.size() ? steps.start_step[seg + 1] : n_steps;
    const long next = std::min({next_sample, next_jump, n_steps});
    if (auto s = cvode.advance(next * o.dt, x); !s) return Error{s.message()};
    k = next;
    const std::size_t before = seg;
    advance_segment(k);
    if (seg != before && k < n_steps) {
      if (auto s = cvode.restart(k * o.dt, x, steps.u[seg]); !s) return Error{s.message()};
    }
    if (k % per_sample == 0) out.push_back({k * o.dt, x, steps.u[seg]});
  }
  return out;
}

}  // namespace rdip::model
