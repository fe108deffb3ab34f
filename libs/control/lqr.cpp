#include "control/lqr.h"

#include "control/robust_lqr.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <mutex>
#include <unsupported/Eigen/MatrixFunctions>

namespace rdip::control {

std::vector<std::string> LqrOptions::validate() const {
  std::vector<std::string> p;
  for (int i = 0; i < 6; ++i)
    if (!(q[i] >= 0) || !std::isfinite(q[i]))
      p.push_back("lqr.q[" + std::to_string(i) + "] must be finite and >= 0");
  if (!(r > 0) || !std::isfinite(r)) p.push_back("lqr.r must be finite and > 0");
  if (!(dt > 0 && dt <= 0.1)) p.push_back("lqr.dt must be in (0, 0.1] s");
  if (!(u_max > 0)) p.push_back("lqr.u_max must be > 0");
  if (max_iterations < 1) p.push_back("lqr.max_iterations must be >= 1");
  if (!(robust_spread >= 0 && robust_spread <= 0.5)) p.push_back("lqr.robust_spread must be in [0, 0.5]");
  if (robust_samples < 1 || robust_samples > 1024) p.push_back("lqr.robust_samples must be in [1, 1024]");
  if (robust_iterations < 1 || robust_iterations > 100000) p.push_back("lqr.robust_iterations must be in [1, 100000]");
  return p;
}

Discretization discretize(const model::Linearization& lin, double dt) {
  Eigen::Matrix<double, 7, 7> m = Eigen::Matrix<double, 7, 7>::Zero();
  m.topLeftCorner<6, 6>() = lin.A * dt;
  m.topRightCorner<6, 1>() = lin.B * dt;
  const Eigen::Matrix<double, 7, 7> e = m.exp();
  return {e.topLeftCorner<6, 6>(), e.topRightCorner<6, 1>()};
}

Result<Dlqr> dlqr(const Discretization& d, const LqrOptions& o) {
  model::Matrix6 Q = model::Matrix6::Zero();
  for (int i = 0; i < 6; ++i) Q(i, i) = o.q[i];
  const auto& A = d.Ad;
  const auto& B = d.Bd;
  model::Matrix6 P = Q;
  for (int it = 0; it < o.max_iterations; ++it) {
    const double s = o.r + (B.transpose() * P * B)(0, 0);
    const Gain K = (B.transpose() * P * A) / s;
    model::Matrix6 next = Q + A.transpose() * P * (A - B * K);
    next = 0.5 * (next + next.transpose());
    const double change = (next - P).norm() / std::max(1.0, next.norm());
    P = next;
    if (!P.allFinite()) return Error{"the Riccati iteration diverged"};
    if (change < o.tolerance) return Dlqr{Gain((B.transpose() * P * A) / (o.r + (B.transpose() * P * B)(0, 0))), P};
  }
  return Error{"the Riccati iteration did not converge in " + std::to_string(o.max_iterations) +
               " iterations"};
}

model::Vector6 state_error(const model::State& x, model::Equilibrium ep) {
  const model::Target t = model::target_angles(ep);
  model::Vector6 e;
  e << model::wrap_angle(x.theta), model::wrap_angle(x.alpha - t.alpha),
      model::wrap_angle(x.beta - t.beta), x.dtheta, x.dalpha, x.dbeta;
  return e;
}

namespace {

// The robust refinement costs ~0.1 s per equilibrium; every evaluation and catch of a process
// designs on the same few models, so its gains are kept (a process-wide memo, bounded).
Result<Gain> cached_robust_gain(const model::Params& params, model::Equilibrium ep, const LqrOptions& o,
                                const Dlqr& classic) {
  struct Entry {
    std::vector<double> key;
    Gain K;
  };
  static std::mutex mutex;
  static std::vector<Entry> memo;
  static_assert(sizeof(model::Params) == 19 * sizeof(double), "Params: doubles only");
  std::vector<double> key(sizeof(model::Params) / sizeof(double));
  std::memcpy(key.data(), &params, sizeof(model::Params));
  key.insert(key.end(), o.q.begin(), o.q.end());
  key.insert(key.end(), {o.r, o.dt, o.robust_spread, double(o.robust_samples), double(o.robust_iterations),
                         o.tolerance, double(o.max_iterations), double(static_cast<int>(ep))});
  {
    std::lock_guard<std::mutex> lock(mutex);
    for (const Entry& e : memo)
      if (e.key == key) return e.K;
  }
  auto rg = robust_gain(params, ep, o, classic);
  if (!rg) return Error{rg.message()};
  std::lock_guard<std::mutex> lock(mutex);
  if (memo.size() >= 64) memo.erase(memo.begin());
  memo.push_back({key, rg->K});
  return rg->K;
}

}  // namespace

Result<LqrController> LqrController::create(const model::Params& params, const LqrOptions& o) {
  if (auto p = o.validate(); !p.empty()) return Error{join_problems(p)};
  const model::Coefficients h = model::coefficients(params);
  LqrController c;
  c.u_max_ = o.u_max;
  for (int i = 0; i < 4; ++i) {
    const auto ep = static_cast<model::Equilibrium>(i);
    const auto d = discretize(model::linearize(h, model::equilibrium_state(ep), 0.0), o.dt);
    auto k = dlqr(d, o);
    if (!k) return Error{"LQR about EP" + std::to_string(i) + ": " + k.message()};
    c.p_[i] = k->P;
    c.level_[i] = o.u_max * o.u_max / (k->K * k->P.inverse() * k->K.transpose())(0, 0);
    // The catch region stays the classic design's (its P and level): the robust gain's own
    // Lyapunov level set is smaller, and with it a deployed policy met an alpha' impulse at EP1
    // outside the region and did not recover (docs/realtime.md).
    if (o.robust_spread > 0) {
      auto rg = cached_robust_gain(params, ep, o, *k);
      if (!rg) return Error{"robust LQR about EP" + std::to_string(i) + ": " + rg.message()};
      k->K = *rg;
    }
    c.k_[i] = k->K;
    const model::Matrix6 cl = d.Ad - d.Bd * k->K;
    c.radius_[i] = cl.eigenvalues().cwiseAbs().maxCoeff();
  }
  return c;
}

double LqrController::catch_level(const model::State& x, model::Equilibrium ep) const {
  const int i = static_cast<int>(ep);
  const model::Vector6 e = state_error(x, ep);
  const double v = (e.transpose() * p_[i] * e)(0, 0) / level_[i];
  return std::isfinite(v) ? v : INFINITY;
}

double LqrController::control(const model::State& x, model::Equilibrium ep) const {
  const double u = -(k_[static_cast<int>(ep)] * state_error(x, ep))(0, 0);
  if (!std::isfinite(u)) return 0.0;
  return std::clamp(u, -u_max_, u_max_);
}

bool in_catch_region(const model::State& x, model::Equilibrium ep, double angle_tol,
                     double rate_tol) {
  const model::Vector6 e = state_error(x, ep);
  return std::abs(e[1]) < angle_tol && std::abs(e[2]) < angle_tol && std::abs(e[4]) < rate_tol &&
         std::abs(e[5]) < rate_tol;
}

}  // namespace rdip::control
