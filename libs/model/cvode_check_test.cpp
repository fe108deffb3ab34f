#include "model/cvode_check.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "model/energy.h"

namespace rdip::model {
namespace {

const Coefficients kH = coefficients(Params{});

TEST(CvodeCheck, PaperStepStaysWithinThresholds) {
  auto r = cvode_check(kH, {0, 0.3, -0.2, 1.0, 2.0, -3.0}, {{0.0, 10.0}, {0.5, -20.0}}, 2.0);
  ASSERT_TRUE(r.ok()) << r.message();
  EXPECT_FALSE(r->exceeded);
  EXPECT_EQ(r->time_to_exceed, -1);
  EXPECT_GT(r->max_angle_error, 0.0);  // RK4 is not exact: the comparison really ran
  EXPECT_LT(r->max_angle_error, 1e-3);
  EXPECT_EQ(r->samples, 2001);
}

TEST(CvodeCheck, CoarseStepIsFlaggedWithTheTimeItParts) {
  DivergenceOptions o;
  o.dt = 0.02;
  o.sample = 0.02;
  auto r = cvode_check(kH, {1.0, 2.0, -2.5, -4.0, 6.0, 10.0}, {{0.0, -30.0}, {1.2, 40.0}}, 4.0, o);
  ASSERT_TRUE(r.ok()) << r.message();
  EXPECT_TRUE(r->exceeded);
  EXPECT_GT(r->time_to_exceed, 0.0);
  EXPECT_LT(r->time_to_exceed, 4.0);
  EXPECT_GT(std::max(r->max_angle_error, r->max_rate_error), 1e-3);
}

TEST(CvodeCheck, BadInputIsAnError) {
  auto r = cvode_check(kH, {}, {{0.0, 1.0}, {0.0005, 2.0}}, 1.0);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("multiple of dt"), std::string::npos) << r.message();
}

// The project's chaotic test trajectories (issue 26): the arm spinning at 3 rad/s (u = 0), no
// damping, the pendulums near EP3 (upright) with some motion, 2 s.
Coefficients undamped() {
  Params p;
  p.c1 = p.c2 = 0.0;
  return coefficients(p);
}
const State kChaotic[] = {
    {0, 0.3, -0.2, 3, 2, -3}, {0, 0.0, 0.3, 3, 1, -4}, {0, -0.4, 0.1, 3, 2, 2}, {0, 0.15, -0.3, -3, -1, 3}};
const InputSignal kSpin = {{0.0, 0.0}};

// An independent solution: RK4 in long double (64-bit mantissa) at 20 us, on the same grid of
// 1 ms samples; its own error is ~(0.02)^4 of RK4's at 1 ms, about 1e-12 rad here.
std::vector<StateT<long double>> long_double_truth(const Coefficients& h, const State& x0, double duration) {
  using L = long double;
  StateT<L> x{x0.theta, x0.alpha, x0.beta, x0.dtheta, x0.dalpha, x0.dbeta};
  std::vector<StateT<L>> out{x};
  const long samples = std::lround(duration / 1e-3), sub = 50;
  const L dt = 1e-3L / sub, w = dt / 6;
  for (long i = 0; i < samples; ++i) {
    for (long k = 0; k < sub; ++k) {
      auto f = [&](const StateT<L>& s) { return derivative<L>(h, s, 0.0L); };
      const auto k1 = f(x), k2 = f(add_scaled(x, dt / 2, k1)), k3 = f(add_scaled(x, dt / 2, k2)),
                 k4 = f(add_scaled(x, dt, k3));
      x = add_scaled(add_scaled(add_scaled(add_scaled(x, w, k1), 2 * w, k2), 2 * w, k3), w, k4);
    }
    out.push_back(x);
  }
  return out;
}

double angle_error(const std::vector<Sample>& a, const std::vector<StateT<long double>>& truth) {
  EXPECT_EQ(a.size(), truth.size());
  double e = 0;
  for (std::size_t i = 0; i < std::min(a.size(), truth.size()); ++i)
    e = std::max({e, static_cast<double>(std::abs(a[i].x.theta - truth[i].theta)),
                  static_cast<double>(std::abs(a[i].x.alpha - truth[i].alpha)),
                  static_cast<double>(std::abs(a[i].x.beta - truth[i].beta))});
  return e;
}

SimOptions reference_options(double duration) {
  SimOptions o;
  o.integrator = Integrator::kCvode;
  o.duration = duration;
  o.sample = 1e-3;
  return o;
}

// The defaults: the reference within 1e-8 rad of the truth and of the 100x tighter solve, at
// least 100x closer than RK4 at 1 ms, and its estimated error within a factor 10 of the true one.
TEST(CvodeCheck, ChaoticReferenceKnowsItsErrorAndJudgesRk4) {
  const Coefficients h = undamped();
  for (const State& x0 : kChaotic) {
    auto r = cvode_check(h, x0, kSpin, 2.0);
    ASSERT_TRUE(r.ok()) << r.message();
    auto ref = simulate(h, x0, kSpin, reference_options(2.0));
    ASSERT_TRUE(ref.ok()) << ref.message();
    const double truth = angle_error(*ref, long_double_truth(h, x0, 2.0));
    const double estimate = r->reference.error.angle;
    std::printf("from alpha=%.2f: reference error %.2g rad (estimate %.2g), RK4 at 1 ms %.2g rad\n", x0.alpha, truth,
                estimate, r->max_angle_error);
    ASSERT_TRUE(r->reference_estimated);
    EXPECT_LE(truth, 1e-8) << "from alpha=" << x0.alpha;
    EXPECT_LE(estimate, 1e-8) << "from alpha=" << x0.alpha;
    EXPECT_GE(estimate, truth / 10) << "from alpha=" << x0.alpha;
    EXPECT_LE(estimate, truth * 10) << "from alpha=" << x0.alpha;
    EXPECT_GE(r->max_angle_error, 100 * truth) << "from alpha=" << x0.alpha;
    EXPECT_TRUE(r->reference_judges_rk4) << describe(*r);
    EXPECT_NE(describe(*r).find("it judges RK4"), std::string::npos) << describe(*r);
  }
}

// The old defaults (rtol 1e-10, atol 1e-12, order up to 12) are looser than RK4 on these runs,
// and the check says so instead of reporting their difference as RK4's error.
TEST(CvodeCheck, LooseReferenceSaysItCannotJudge) {
  const Coefficients h = undamped();
  DivergenceOptions o;
  o.cvode.rtol = 1e-10;
  o.cvode.atol = 1e-12;
  o.cvode.max_order = 12;
  int unjudged = 0;
  for (const State& x0 : kChaotic) {
    auto r = cvode_check(h, x0, kSpin, 2.0, o);
    ASSERT_TRUE(r.ok()) << r.message();
    EXPECT_GT(r->reference.error.angle, 1e-8) << describe(*r);
    if (!r->reference_judges_rk4) {
      ++unjudged;
      EXPECT_NE(describe(*r).find("NOT accurate enough to judge RK4"), std::string::npos) << describe(*r);
    }
  }
  EXPECT_EQ(unjudged, 4);
}

// Without damping and at constant arm speed the Jacobi integral (energy.h) is conserved: the
// reference keeps it to 1e-12 of its size over the chaotic runs, RK4 at 1 ms and the old
// defaults do not.
TEST(CvodeCheck, ChaoticReferenceConservesTheJacobiIntegral) {
  const Coefficients h = undamped();
  auto drift = [&](const State& x0, const SimOptions& o) -> double {
    auto traj = simulate(h, x0, kSpin, o);
    EXPECT_TRUE(traj.ok()) << traj.message();
    return traj.ok() ? jacobi_drift(h, x0, *traj) : INFINITY;
  };
  SimOptions old = reference_options(2.0);
  old.cvode = {};
  old.cvode.rtol = 1e-10;
  old.cvode.atol = 1e-12;
  old.cvode.max_order = 12;
  SimOptions rk4 = reference_options(2.0);
  rk4.integrator = Integrator::kRk4;
  for (const State& x0 : kChaotic) {
    const double ref = drift(x0, reference_options(2.0)), by_rk4 = drift(x0, rk4), by_old = drift(x0, old);
    std::printf("Jacobi drift from alpha=%.2f: reference %.2g, RK4 at 1 ms %.2g, old defaults %.2g\n", x0.alpha, ref,
                by_rk4, by_old);
    EXPECT_LT(ref, 1e-11) << "from alpha=" << x0.alpha;
    EXPECT_GT(by_rk4, 100 * ref) << "from alpha=" << x0.alpha;
    EXPECT_GT(by_old, 10 * ref) << "from alpha=" << x0.alpha;
  }
}

TEST(CvodeCheck, EstimateCanBeSkipped) {
  DivergenceOptions o;
  o.estimate_reference = false;
  auto r = cvode_check(kH, {0, 0.3, -0.2, 1.0, 2.0, -3.0}, {{0.0, 10.0}}, 0.5, o);
  ASSERT_TRUE(r.ok()) << r.message();
  EXPECT_FALSE(r->reference_estimated);
  EXPECT_FALSE(r->reference_judges_rk4);
  EXPECT_NE(describe(*r).find("not estimated"), std::string::npos);
}

}  // namespace
}  // namespace rdip::model
