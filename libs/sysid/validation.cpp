#include "sysid/validation.h"

#include <algorithm>
#include <cmath>

#include "core/format.h"

namespace rdip::sysid {

Result<Validation> validate_model(const Dataset& d, const model::Params& p, double segment) {
  if (auto v = model::validate(p); !v.empty()) return Error{"parameters: " + join_problems(v)};
  const auto margin = static_cast<std::size_t>(std::lround(0.1 / d.dt));
  if (d.size() < 2 * margin + 10) return Error{d.name + ": too short to validate"};
  const auto h = model::coefficients(p);
  Validation v;
  v.segment = segment;
  model::State x = d.state(margin);
  double sa = 0, sb = 0;
  for (std::size_t k = margin; k + margin < d.size(); ++k) {
    if (k > margin) x = model::rk4_step(h, x, 0.5 * (d.u(k - 1) + d.u(k)), d.dt);
    if (!std::isfinite(x.alpha) || !std::isfinite(x.beta))
      return Error{d.name + ": the simulation went non-finite at t = " + format_number(d.t[k], 6) + " s"};
    v.t.push_back(d.t[k]);
    v.theta.push_back(d.theta.x[k]);
    v.u.push_back(d.u(k));
    v.alpha_measured.push_back(d.alpha.x[k]);
    v.beta_measured.push_back(d.beta.x[k]);
    v.alpha_simulated.push_back(x.alpha);
    v.beta_simulated.push_back(x.beta);
    const double ea = x.alpha - d.alpha.x[k], eb = x.beta - d.beta.x[k];
    sa += ea * ea, sb += eb * eb;
    v.open_loop.max_alpha = std::max(v.open_loop.max_alpha, std::abs(ea));
    v.open_loop.max_beta = std::max(v.open_loop.max_beta, std::abs(eb));
  }
  v.open_loop.residuals = 2 * v.t.size();
  v.open_loop.rms_alpha = std::sqrt(sa / static_cast<double>(v.t.size()));
  v.open_loop.rms_beta = std::sqrt(sb / static_cast<double>(v.t.size()));
  if (segment > 0) v.segmented = trajectory_error({d}, p, segment, d.dt);
  return v;
}

}  // namespace rdip::sysid
