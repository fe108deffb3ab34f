#include "sysid/identifiability.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>

namespace rdip::sysid {

IdentifiabilityReport identifiability(const std::vector<double>& jacobian, std::size_t rows,
                                      const std::vector<std::string>& names, const std::vector<double>& values,
                                      const std::vector<double>& scales, double residual_rms,
                                      const IdentifiabilityOptions& o) {
  IdentifiabilityReport rep;
  rep.residual_rms = residual_rms;
  const auto n = static_cast<Eigen::Index>(names.size());
  const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> J(
      jacobian.data(), static_cast<Eigen::Index>(rows), n);
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeThinV);
  const Eigen::VectorXd s = svd.singularValues();
  const Eigen::MatrixXd& V = svd.matrixV();
  const double smax = s.size() ? s(0) : 0.0;
  for (Eigen::Index k = 0; k < s.size(); ++k) rep.singular_values.push_back(smax > 0 ? s(k) / smax : 0.0);
  // Variance of q_i = p_i / scale_i: sigma^2 sum_k V_ik^2 / s_k^2, a direction with s_k ~ 0
  // making it infinite.
  const double sigma2 = residual_rms * residual_rms;
  for (Eigen::Index i = 0; i < n; ++i) {
    double var = 0;
    for (Eigen::Index k = 0; k < s.size(); ++k) {
      const double w = V(i, k) * V(i, k);
      if (w < 1e-24) continue;
      var += s(k) > 1e-12 * smax ? w * sigma2 / (s(k) * s(k)) : INFINITY;
    }
    ParameterIdentifiability p;
    p.name = names[static_cast<std::size_t>(i)];
    p.value = values[static_cast<std::size_t>(i)];
    const double std_p = std::sqrt(var) * scales[static_cast<std::size_t>(i)];
    p.relative_std = p.value != 0 ? std_p / std::abs(p.value) : INFINITY;
    p.determined = p.relative_std <= o.threshold;
    rep.parameters.push_back(p);
  }
  for (Eigen::Index k = 0; k < s.size(); ++k) {
    if (!(smax > 0) || s(k) / smax >= o.direction_cutoff) continue;
    UndeterminedDirection d;
    d.singular_value = s(k) / smax;
    for (Eigen::Index i = 0; i < n; ++i) d.vector.push_back(V(i, k));
    for (Eigen::Index i = 0; i < n; ++i)
      if (std::abs(V(i, k)) >= 0.1) d.combination.emplace_back(names[static_cast<std::size_t>(i)], V(i, k));
    std::sort(d.combination.begin(), d.combination.end(),
              [](const auto& a, const auto& b) { return std::abs(a.second) > std::abs(b.second); });
    rep.undetermined.push_back(d);
  }
  return rep;
}

}  // namespace rdip::sysid
