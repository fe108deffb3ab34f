#include "nn/grad_check.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <ostream>

namespace rdip::nn {

std::ostream& operator<<(std::ostream& out, const GradCheckReport& r) {
  return out << "max rel error " << r.max_rel_error << " (abs " << r.max_abs_error << ") at "
             << r.worst_index << ": analytic " << r.analytic_at_worst << ", numeric "
             << r.numeric_at_worst << "; " << r.checked << " coordinates";
}

GradCheckReport check_gradient(const std::function<double(const Eigen::VectorXd&)>& f,
                               const Eigen::VectorXd& x, const Eigen::VectorXd& analytic,
                               const GradCheckOptions& options) {
  assert(x.size() == analytic.size());
  GradCheckReport report;
  const double floor =
      std::max(options.floor * (analytic.size() > 0 ? analytic.cwiseAbs().maxCoeff() : 0.0), 1e-300);
  Eigen::VectorXd probe = x;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    probe(i) = x(i) + options.step;
    const double up = f(probe);
    probe(i) = x(i) - options.step;
    const double down = f(probe);
    probe(i) = x(i);
    const double numeric = (up - down) / (2 * options.step);
    const double abs_error = std::abs(analytic(i) - numeric);
    const double rel_error =
        abs_error / std::max({std::abs(analytic(i)), std::abs(numeric), floor});
    report.max_abs_error = std::max(report.max_abs_error, abs_error);
    if (rel_error > report.max_rel_error || report.worst_index < 0) {
      report.max_rel_error = rel_error;
      report.worst_index = i;
      report.analytic_at_worst = analytic(i);
      report.numeric_at_worst = numeric;
    }
    ++report.checked;
  }
  return report;
}

}  // namespace rdip::nn
