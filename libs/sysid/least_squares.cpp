#include "sysid/least_squares.h"

#include <Eigen/Dense>

#include <cmath>

#include "core/format.h"

namespace rdip::sysid {

namespace {

// Samples with the arm at rest, at least `settle` after it last moved and away from both ends.
std::vector<std::size_t> free_swing_samples(const Dataset& d, const LeastSquaresOptions& o) {
  std::vector<std::size_t> idx;
  const auto margin = static_cast<std::size_t>(std::ceil(o.settle / d.dt));
  std::size_t rest_since = 0;
  bool resting = false;
  for (std::size_t k = 0; k < d.size(); ++k) {
    const bool at_rest = std::abs(d.theta.dx[k]) < o.max_arm_speed && std::abs(d.theta.ddx[k]) < o.max_arm_accel;
    if (!at_rest) {
      resting = false;
      continue;
    }
    if (!resting) resting = true, rest_since = k;
    if (k >= rest_since + margin && k >= margin && k + margin < d.size()) idx.push_back(k);
  }
  // Drop the last `margin` samples of each resting stretch too: the arm starts moving after them.
  std::vector<std::size_t> kept;
  for (std::size_t i = 0; i < idx.size(); ++i) {
    const std::size_t k = idx[i];
    bool moves_soon = false;
    for (std::size_t j = k + 1; j <= k + margin && j < d.size(); ++j)
      if (!(std::abs(d.theta.dx[j]) < o.max_arm_speed && std::abs(d.theta.ddx[j]) < o.max_arm_accel)) {
        moves_soon = true;
        break;
      }
    if (!moves_soon) kept.push_back(k);
  }
  return kept;
}

// Eq. (11) on column-scaled Y, with the figures the report shows.
Result<PendulumEstimate> solve(const Eigen::MatrixX2d& Y, const Eigen::VectorXd& X, const char* which) {
  PendulumEstimate e;
  e.samples = static_cast<std::size_t>(Y.rows());
  const Eigen::Vector2d scale = Y.colwise().norm().transpose();
  if (!(scale.minCoeff() > 0)) return Error{std::string(which) + ": the pendulum does not swing (a regressor is zero)"};
  const Eigen::MatrixX2d Ys = Y * scale.cwiseInverse().asDiagonal();
  Eigen::JacobiSVD<Eigen::MatrixX2d> svd(Ys, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const auto s = svd.singularValues();
  e.condition = s(1) > 0 ? s(0) / s(1) : INFINITY;
  if (!(e.condition < 1e8)) return Error{std::string(which) + ": degenerate regression (condition " + format_number(e.condition, 3) + ")"};
  const Eigen::Vector2d zs = svd.solve(X);
  const Eigen::Vector2d z = zs.cwiseQuotient(scale);
  e.zeta1 = z(0), e.zeta2 = z(1);
  const Eigen::VectorXd r = X - Y * z;
  const double n = static_cast<double>(Y.rows());
  e.residual_rms = std::sqrt(r.squaredNorm() / n);
  e.target_rms = std::sqrt(X.squaredNorm() / n);
  const double sigma2 = r.squaredNorm() / std::max(1.0, n - 2);
  const Eigen::Matrix2d cov = sigma2 * (Y.transpose() * Y).inverse();
  e.zeta2_std = std::sqrt(std::max(0.0, cov(1, 1)));
  return e;
}

}  // namespace

Result<LeastSquaresResult> identify_least_squares(const std::vector<Dataset>& data, const model::Params& given,
                                                  const LeastSquaresOptions& o) {
  if (data.empty()) return Error{"least squares: no recordings"};
  std::vector<std::pair<const Dataset*, std::size_t>> rows;
  double seconds = 0;
  for (const auto& d : data)
    for (std::size_t k : free_swing_samples(d, o)) rows.emplace_back(&d, k), seconds += d.dt;
  if (seconds < o.min_samples_time)
    return Error{"least squares: " + format_number(seconds, 3) + " s of free swing (arm at rest, |theta'| < " +
                 format_number(o.max_arm_speed) + " rad/s) found, " + format_number(o.min_samples_time) +
                 " s needed: record with the free-swing excitation"};
  const model::Params& p = given;
  const auto n = static_cast<Eigen::Index>(rows.size());

  // Pendulum 2 first: its equation does not involve c1 or Ixx1.
  Eigen::MatrixX2d Y(n, 2);
  Eigen::VectorXd X(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Dataset& d = *rows[i].first;
    const std::size_t k = rows[i].second;
    const double a = d.alpha.x[k], b = d.beta.x[k], da = d.alpha.dx[k], db = d.beta.dx[k];
    const double dda = d.alpha.ddx[k], ddb = d.beta.ddx[k];
    X(i) = dda + ddb;
    Y(i, 0) = std::sin(a + b) - (p.L1 / p.g) * (std::cos(b) * dda + std::sin(b) * da * da);
    Y(i, 1) = -db;
  }
  auto e2 = solve(Y, X, "pendulum 2");
  if (!e2) return Error{"least squares: " + e2.message()};
  const double J2 = p.M2 * p.g * p.l2 / e2->zeta1;  // Ixx2 + M2 l2^2, Eq. (12)
  e2->Ixx = J2 - p.M2 * p.l2 * p.l2;
  e2->c = J2 * e2->zeta2;

  const double h4 = p.M2 * p.L1 * p.l2, h5 = p.g * (p.M1 * p.l1 + p.M2 * p.L1);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Dataset& d = *rows[i].first;
    const std::size_t k = rows[i].second;
    const double a = d.alpha.x[k], b = d.beta.x[k], da = d.alpha.dx[k], db = d.beta.dx[k];
    const double dphi = da + db, ddphi = d.alpha.ddx[k] + d.beta.ddx[k];
    X(i) = d.alpha.ddx[k];
    Y(i, 0) = std::sin(a) - (h4 / h5) * (std::cos(b) * ddphi - std::sin(b) * dphi * dphi) + (e2->c / h5) * db;
    Y(i, 1) = -da;
  }
  auto e1 = solve(Y, X, "pendulum 1");
  if (!e1) return Error{"least squares: " + e1.message()};
  const double J1 = h5 / e1->zeta1;  // Ixx1 + M1 l1^2 + M2 L1^2
  e1->Ixx = J1 - p.M1 * p.l1 * p.l1 - p.M2 * p.L1 * p.L1;
  e1->c = J1 * e1->zeta2;

  for (const auto* e : {&*e1, &*e2})
    if (!(e->Ixx > 0))
      return Error{"least squares: pendulum " + std::string(e == &*e1 ? "1" : "2") + " gives Ixx = " +
                   format_number(e->Ixx, 4) + " kg m^2 <= 0: the given masses and lengths do not fit the data"};
  LeastSquaresResult r{*e1, *e2, given};
  r.params.Ixx1 = e1->Ixx, r.params.c1 = e1->c;
  r.params.Ixx2 = e2->Ixx, r.params.c2 = e2->c;
  return r;
}

}  // namespace rdip::sysid
