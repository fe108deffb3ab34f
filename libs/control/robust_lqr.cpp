#include "control/robust_lqr.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <array>
#include <cmath>
#include <limits>
#include <vector>

#include "core/rng.h"

namespace rdip::control {

namespace {

using model::Matrix6;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Kron = Eigen::Matrix<double, 36, 36>;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::uint64_t kPlantSeed = 0x5EED'0F'C47C4ULL;  // the sampled plants (fixed: deterministic gains)

double spectral_radius(const Matrix6& m) { return m.eigenvalues().cwiseAbs().maxCoeff(); }

// X = C + F X G' for 6x6 X, by vec: (I - G (x) F) vec(X) = vec(C).
Matrix6 stein(const Matrix6& F, const Matrix6& G, const Matrix6& C) {
  Kron k;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) k.block<6, 6>(6 * i, 6 * j) = -G(i, j) * F;
  k += Kron::Identity();
  const Eigen::Matrix<double, 36, 1> x = k.partialPivLu().solve(Eigen::Map<const Eigen::Matrix<double, 36, 1>>(C.data()));
  Matrix6 X = Eigen::Map<const Matrix6>(x.data());
  return 0.5 * (X + X.transpose());
}

Matrix6 weights(const LqrOptions& o, const Gain& K) {
  Matrix6 M = K.transpose() * o.r * K;
  for (int i = 0; i < 6; ++i) M(i, i) += o.q[i];
  return M;
}

struct Plants {
  std::vector<Discretization> d;  // the design model first
};

Plants plants(const model::Params& params, model::Equilibrium ep, const LqrOptions& o, double fraction,
              const std::vector<std::array<double, 19>>& draws) {
  Plants p;
  const model::State x = model::equilibrium_state(ep);
  p.d.push_back(discretize(model::linearize(model::coefficients(params), x, 0.0), o.dt));
  const auto& fields = model::param_fields();
  for (const auto& u : draws) {
    model::Params m = params;
    for (std::size_t k = 0; k < fields.size(); ++k) m.*(fields[k].member) *= 1.0 + fraction * u[k];
    p.d.push_back(discretize(model::linearize(model::coefficients(m), x, 0.0), o.dt));
  }
  return p;
}

// The mean cost over the plants and its gradient in K (inf when a plant's loop is unstable).
double mean_cost(const Plants& p, const LqrOptions& o, const Gain& K, const Matrix6& S0, Gain* grad, double* radius) {
  double total = 0, worst = 0;
  Gain g = Gain::Zero();
  const Matrix6 M = weights(o, K);
  for (const Discretization& d : p.d) {
    const Matrix6 F = d.Ad - d.Bd * K;
    const double rho = spectral_radius(F);
    worst = std::max(worst, rho);
    if (!(rho < 1.0)) return kInf;
    const Matrix6 P = stein(F.transpose(), F.transpose(), M);  // P = M + F' P F
    total += (P * S0).trace();
    if (grad) {
      const Matrix6 S = stein(F, F, S0);  // S = S0 + F S F'
      const Gain E = (o.r + (d.Bd.transpose() * P * d.Bd)(0, 0)) * K - d.Bd.transpose() * P * d.Ad;
      g += 2.0 * E * S;
    }
  }
  const double n = static_cast<double>(p.d.size());
  if (grad) *grad = g / n;
  if (radius) *radius = worst;
  return total / n;
}

// BFGS on x = K ./ scale (the gain's entries span 3 decades), with a backtracking line search
// that rejects any step that leaves a plant unstable.
Gain minimise(const Plants& p, const LqrOptions& o, Gain K, const Matrix6& S0, const Gain& scale) {
  auto f = [&](const Vec6& x, Vec6* gx) {
    const Gain k = (x.array() * scale.transpose().array()).matrix().transpose();
    Gain gk;
    const double v = mean_cost(p, o, k, S0, gx ? &gk : nullptr, nullptr);
    if (gx && std::isfinite(v)) *gx = (gk.array() * scale.array()).matrix().transpose();
    return v;
  };
  Vec6 x = (K.array() / scale.array()).matrix().transpose(), g;
  double fx = f(x, &g);
  if (!std::isfinite(fx)) return K;
  Matrix6 H = Matrix6::Identity();
  for (int it = 0; it < o.robust_iterations; ++it) {
    Vec6 dir = -H * g;
    if (g.dot(dir) >= 0) H = Matrix6::Identity(), dir = -g;
    double t = 1.0, ft = kInf;
    Vec6 xt, gt;
    for (int back = 0; back < 40; ++back, t *= 0.5) {
      xt = x + t * dir;
      ft = f(xt, &gt);
      if (std::isfinite(ft) && ft <= fx + 1e-4 * t * g.dot(dir)) break;
      ft = kInf;
    }
    if (!std::isfinite(ft)) break;
    const Vec6 s = xt - x, y = gt - g;
    const bool done = fx - ft <= 1e-12 * std::abs(fx);
    x = xt, fx = ft, g = gt;
    if (done) break;
    const double sy = s.dot(y);
    if (sy > 1e-16) {
      const Matrix6 I = Matrix6::Identity();
      H = (I - s * y.transpose() / sy) * H * (I - y * s.transpose() / sy) + s * s.transpose() / sy;
    }
  }
  return (x.array() * scale.transpose().array()).matrix().transpose();
}

std::vector<std::array<double, 19>> draws(const LqrOptions& o) {
  const auto& fields = model::param_fields();
  std::vector<std::array<double, 19>> u(static_cast<std::size_t>(o.robust_samples));
  Rng rng(kPlantSeed);
  for (auto& d : u)
    for (std::size_t k = 0; k < fields.size(); ++k)
      d[k] = fields[k].kind == model::FieldKind::kGravity ? 0.0 : rng.uniform(-o.robust_spread, o.robust_spread);
  return u;
}

}  // namespace

Result<double> robust_cost(const model::Params& params, model::Equilibrium ep, const LqrOptions& o, const Dlqr& classic,
                           const Gain& K, Gain* grad) {
  const Plants p = plants(params, ep, o, 1.0, draws(o));
  const double v = mean_cost(p, o, K, classic.P.inverse() / 6.0, grad, nullptr);
  if (!std::isfinite(v)) return Error{"a sampled plant's closed loop is not stable"};
  return v;
}

Result<model::Matrix6> closed_loop_cost(const Discretization& d, const Gain& K, const LqrOptions& o) {
  const Matrix6 F = d.Ad - d.Bd * K;
  if (!(spectral_radius(F) < 1.0)) return Error{"the closed loop is not stable"};
  return stein(F.transpose(), F.transpose(), weights(o, K));
}

Result<RobustGain> robust_gain(const model::Params& params, model::Equilibrium ep, const LqrOptions& o,
                               const Dlqr& classic) {
  const std::vector<std::array<double, 19>> u = draws(o);
  const Matrix6 S0 = classic.P.inverse() / 6.0;
  Gain scale = classic.K.cwiseAbs();
  for (int j = 0; j < 6; ++j)
    if (!(scale(j) > 0)) scale(j) = 1.0;
  RobustGain out;
  const Plants full = plants(params, ep, o, 1.0, u);
  out.nominal_cost = mean_cost(full, o, classic.K, S0, nullptr, nullptr);
  Gain K = classic.K;
  for (double fraction : {0.25, 0.5, 0.75, 1.0}) {
    const Plants p = fraction == 1.0 ? full : plants(params, ep, o, fraction, u);
    if (!std::isfinite(mean_cost(p, o, K, S0, nullptr, nullptr)))
      return Error{"no gain keeps every plant within +-" + std::to_string(fraction * o.robust_spread) +
                   " of the design model stable"};
    K = minimise(p, o, K, S0, scale);
  }
  out.K = K;
  out.cost = mean_cost(full, o, K, S0, nullptr, &out.worst_radius);
  auto P = closed_loop_cost(full.d.front(), K, o);
  if (!P) return Error{"the robust gain on the design model: " + P.message()};
  out.P = *P;
  return out;
}

}  // namespace rdip::control
