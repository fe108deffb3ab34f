#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "model/simulate.h"

namespace rdip::model {
namespace {

const Coefficients kH = coefficients(Params{});

SimOptions options(Integrator integrator, double duration, double dt, double sample) {
  SimOptions o;
  o.integrator = integrator;
  o.duration = duration;
  o.dt = dt;
  o.sample = sample;
  o.cvode.rtol = 1e-12;
  o.cvode.atol = 1e-13;
  return o;
}

double max_error(const std::vector<Sample>& a, const std::vector<Sample>& b) {
  EXPECT_EQ(a.size(), b.size());
  double e = 0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    EXPECT_NEAR(a[i].t, b[i].t, 1e-12);
    for (auto m : {&State::theta, &State::alpha, &State::beta, &State::dtheta, &State::dalpha, &State::dbeta})
      e = std::max(e, std::abs(a[i].x.*m - b[i].x.*m));
  }
  return e;
}

// bound: the stated limit on the max abs error over 2 s (rad and rad/s). Runs that pass near the
// unstable equilibria amplify RK4's local error by up to e^(13.5 t), hence the looser bounds.
struct Case {
  State x0;
  InputSignal u;
  double bound;
};
const Case kCases[] = {
    {{0.0, -3.0, 0.1, 0.0, 0.0, 0.0}, {{0.0, 0.0}}, 1e-6},                      // near EP0, free
    {{0.0, 0.3, -0.2, 1.0, 2.0, -3.0}, {{0.0, 10.0}, {0.5, -20.0}}, 2e-3},      // near EP3, driven
    {{1.0, 2.0, -2.5, -4.0, 6.0, 10.0}, {{0.0, -30.0}, {1.2, 40.0}}, 1e-3},     // Eq. (15)-like start
    {{0.0, -3.1, -3.0, 5.0, -8.0, 15.0}, {{0.0, 50.0}, {0.3, -50.0}, {0.9, 0.0}}, 1e-4},
};

// RK4 at the paper's 1 ms against CVODE over 2 s: the bound stated here is what the CVODE
// check's default thresholds are built around.
TEST(Integrators, Rk4AtOneMillisecondTracksCvodeOverTwoSeconds) {
  for (const auto& c : kCases) {
    auto rk = simulate(kH, c.x0, c.u, options(Integrator::kRk4, 2.0, 1e-3, 1e-2));
    auto cv = simulate(kH, c.x0, c.u, options(Integrator::kCvode, 2.0, 1e-3, 1e-2));
    ASSERT_TRUE(rk.ok()) << rk.message();
    ASSERT_TRUE(cv.ok()) << cv.message();
    const double e = max_error(*rk, *cv);
    RecordProperty("max_error", std::to_string(e));
    EXPECT_LT(e, c.bound) << "from alpha=" << c.x0.alpha;
    EXPECT_GT(e, 1e-12);  // RK4 really differs from the reference: the comparison ran
  }
}

// Halving the step divides RK4's error by about 2^4 = 16.
TEST(Integrators, Rk4IsFourthOrder) {
  const Case& c = kCases[2];
  auto ref = simulate(kH, c.x0, c.u, options(Integrator::kCvode, 0.4, 1e-3, 0.04));
  ASSERT_TRUE(ref.ok()) << ref.message();
  double err[3];
  const double dts[3] = {2e-3, 1e-3, 5e-4};
  for (int i = 0; i < 3; ++i) {
    auto rk = simulate(kH, c.x0, c.u, options(Integrator::kRk4, 0.4, dts[i], 0.04));
    ASSERT_TRUE(rk.ok());
    err[i] = max_error(*rk, *ref);
  }
  for (int i = 0; i < 2; ++i) {
    const double ratio = err[i] / err[i + 1];
    EXPECT_GT(ratio, 12.0) << "dt " << dts[i];
    EXPECT_LT(ratio, 20.0) << "dt " << dts[i];
  }
}

TEST(Integrators, SampleRowsAndHeldInput) {
  auto rk = simulate(kH, {}, {{0.0, 1.0}, {0.05, 2.0}}, options(Integrator::kRk4, 0.1, 1e-3, 0.02));
  ASSERT_TRUE(rk.ok());
  ASSERT_EQ(rk->size(), 6u);  // 0, .02, .04, .06, .08, .10
  EXPECT_NEAR(rk->back().t, 0.1, 1e-15);
  EXPECT_EQ((*rk)[2].u, 1.0);
  EXPECT_EQ((*rk)[3].u, 2.0);
  // theta'' = u exactly: theta' = 1 * 0.05 + 2 * 0.05 at the end.
  EXPECT_NEAR(rk->back().x.dtheta, 0.15, 1e-12);
  auto cv = simulate(kH, {}, {{0.0, 1.0}, {0.05, 2.0}}, options(Integrator::kCvode, 0.1, 1e-3, 0.02));
  ASSERT_TRUE(cv.ok());
  EXPECT_NEAR(cv->back().x.dtheta, 0.15, 1e-9);
  EXPECT_NEAR(cv->back().x.theta, 0.5 * 0.05 * 0.05 + 0.05 * 0.05 + 0.5 * 2 * 0.05 * 0.05, 1e-9);
}

TEST(Integrators, RejectsBadOptionsAndInput) {
  auto expect_error = [](SimOptions o, InputSignal u, const std::string& text) {
    auto r = simulate(kH, {}, u, o);
    ASSERT_FALSE(r.ok()) << text;
    EXPECT_NE(r.message().find(text), std::string::npos) << r.message();
  };
  const SimOptions o = options(Integrator::kRk4, 1.0, 1e-3, 1e-2);
  expect_error(o, {{0.0, 1.0}, {0.0105, 2.0}}, "not a multiple of dt");
  expect_error(o, {{0.1, 1.0}}, "must start at t = 0");
  expect_error(o, {{0.0, 1.0}, {0.5, 2.0}, {0.4, 3.0}}, "times must increase");
  expect_error(o, {}, "input is empty");
  expect_error(o, {{0.0, NAN}}, "u must be finite");
  SimOptions bad = o;
  bad.sample = 0.0105;
  expect_error(bad, {{0.0, 0.0}}, "sample (0.0105 s) must be a multiple of dt");
  bad = o;
  bad.dt = -1;
  expect_error(bad, {{0.0, 0.0}}, "dt must be > 0");
  bad = o;
  bad.duration = 0;
  expect_error(bad, {{0.0, 0.0}}, "duration must be > 0");
  auto r = simulate(kH, {NAN, 0, 0, 0, 0, 0}, {{0.0, 0.0}}, o);
  EXPECT_FALSE(r.ok());
}

}  // namespace
}  // namespace rdip::model
