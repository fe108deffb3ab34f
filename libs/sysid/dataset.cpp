#include "sysid/dataset.h"

#include <algorithm>
#include <cmath>

#include "core/format.h"

namespace rdip::sysid {

Result<Dataset> make_dataset(const Recording& r, const std::string& name, const DerivativeOptions& o,
                             const RecordingChecks& checks) {
  if (auto p = check_recording(r, checks); !p.empty()) return Error{name + ": " + join_problems(p)};
  const auto& s = r.samples;
  Dataset d;
  d.name = name;
  std::vector<double> steps;
  for (std::size_t i = 1; i < s.size(); ++i) steps.push_back(s[i].t - s[i - 1].t);
  std::nth_element(steps.begin(), steps.begin() + steps.size() / 2, steps.end());
  d.dt = steps[steps.size() / 2];
  // Onto the uniform grid: a sample the bridge missed (an interval of 2 dt, within the gap
  // check's limit) is filled by linear interpolation; any other interval is an error.
  std::vector<double> th, al, be;
  auto push = [&](double a, const Sample& x, const Sample& y) {
    th.push_back(x.theta + a * (y.theta - x.theta));
    al.push_back(x.alpha + a * (y.alpha - x.alpha));
    be.push_back(x.beta + a * (y.beta - x.beta));
    d.t.push_back(static_cast<double>(d.t.size()) * d.dt);
  };
  push(0, s[0], s[0]);
  for (std::size_t i = 1; i < s.size(); ++i) {
    const double step = s[i].t - s[i - 1].t;
    const long k = std::lround(step / d.dt);
    if (k < 1 || std::abs(step - static_cast<double>(k) * d.dt) > 0.05 * d.dt)
      return Error{name + ": irregular sampling: interval " + format_number(step * 1e3, 4) + " ms at t = " +
                   format_number(s[i - 1].t, 6) + " s against the period " + format_number(d.dt * 1e3, 4) + " ms"};
    for (long j = 1; j <= k; ++j) push(static_cast<double>(j) / static_cast<double>(k), s[i - 1], s[i]);
  }
  auto dth = differentiate(th, d.dt, o), dal = differentiate(al, d.dt, o), dbe = differentiate(be, d.dt, o);
  if (!dth) return Error{name + ": " + dth.message()};
  d.theta = std::move(*dth), d.alpha = std::move(*dal), d.beta = std::move(*dbe);
  return d;
}

}  // namespace rdip::sysid
