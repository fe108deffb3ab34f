#include "control/lqr.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/constants.h"
#include "rig_protocol/encoders.h"

namespace rdip::control {
namespace {

using model::Equilibrium;

LqrController make() {
  auto c = LqrController::create(model::Params{}, LqrOptions{});
  EXPECT_TRUE(c) << c.message();
  return std::move(c).value();
}

TEST(Lqr, ClosedLoopIsStableAboutEveryEquilibrium) {
  const LqrController c = make();
  for (int i = 0; i < 4; ++i) {
    const double rho = c.closed_loop_radius(static_cast<Equilibrium>(i));
    EXPECT_LT(rho, 1.0) << "EP" << i;
    EXPECT_GT(rho, 0.0);
  }
}

TEST(Lqr, DiscretizationMatchesEulerForSmallSteps) {
  const auto h = model::coefficients(model::Params{});
  const auto lin = model::linearize(h, model::equilibrium_state(Equilibrium::kUpUp), 0.0);
  const auto d = discretize(lin, 1e-6);
  EXPECT_LT((d.Ad - (model::Matrix6::Identity() + lin.A * 1e-6)).norm(), 1e-9);
  EXPECT_LT((d.Bd - lin.B * 1e-6).norm(), 1e-9);
}

// The nonlinear model (RK4 at 1 ms, u held 10 ms as in the controller) is held at EP1..EP3 from a
// small perturbation; with exact state and with the bridge's quantised, differenced state.
void hold(Equilibrium ep, bool quantised) {
  const LqrController c = make();
  const auto h = model::coefficients(model::Params{});
  model::State x = model::equilibrium_state(ep);
  x.alpha += 0.05;
  x.beta -= 0.05;
  x.dalpha = 0.3;
  const rig::EncoderSpec enc;
  rig::RateEstimator rt(10), ra(10), rb(10);  // the bridge's default window
  double u = 0;
  double max_err_late = 0;
  for (int k = 0; k < 8000; ++k) {
    model::State m = x;
    if (quantised) {
      m.theta = rig::counts_to_angle(rig::angle_to_counts(x.theta, enc.counts_theta), enc.counts_theta);
      m.alpha = rig::counts_to_angle(rig::angle_to_counts(x.alpha, enc.counts_alpha), enc.counts_alpha);
      m.beta = rig::counts_to_angle(rig::angle_to_counts(x.beta, enc.counts_beta), enc.counts_beta);
      const std::int64_t t = 1'000'000LL * k;
      m.dtheta = rt.add(t, m.theta);
      m.dalpha = ra.add(t, m.alpha);
      m.dbeta = rb.add(t, m.beta);
    }
    if (k % 10 == 0) u = c.control(m, ep);
    x = model::rk4_step(h, x, u, 1e-3);
    if (k > 5000) {
      const auto e = state_error(x, ep);
      max_err_late = std::max({max_err_late, std::abs(e[1]), std::abs(e[2])});
    }
  }
  EXPECT_LT(max_err_late, quantised ? 0.01 : 2e-3) << "EP" << static_cast<int>(ep);
  EXPECT_LT(std::abs(x.dtheta), 2.0);
}

TEST(Lqr, HoldsTheNonlinearModelAtEp1FromAPerturbation) { hold(Equilibrium::kDownUp, false); }
TEST(Lqr, HoldsTheNonlinearModelAtEp2FromAPerturbation) { hold(Equilibrium::kUpDown, false); }
TEST(Lqr, HoldsTheNonlinearModelAtEp3FromAPerturbation) { hold(Equilibrium::kUpUp, false); }
TEST(Lqr, HoldsEp3WithQuantisedEncodersAndDifferencedRates) { hold(Equilibrium::kUpUp, true); }
TEST(Lqr, HoldsEp1WithQuantisedEncodersAndDifferencedRates) { hold(Equilibrium::kDownUp, true); }

TEST(Lqr, ClampsAndRejectsBadOptions) {
  const LqrController c = make();
  model::State x = model::equilibrium_state(Equilibrium::kUpUp);
  x.alpha = 0.5;
  EXPECT_LE(std::abs(c.control(x, Equilibrium::kUpUp)), 50.0);
  LqrOptions bad;
  bad.r = 0;
  bad.q[2] = -1;
  auto r = LqrController::create(model::Params{}, bad);
  ASSERT_FALSE(r);
  EXPECT_NE(r.message().find("lqr.r"), std::string::npos);
  EXPECT_NE(r.message().find("lqr.q[2]"), std::string::npos);
}

TEST(Lqr, CatchRegionUsesWrappedErrors) {
  model::State x = model::equilibrium_state(Equilibrium::kDownUp);
  x.alpha += kTwoPi + 0.1;
  EXPECT_TRUE(in_catch_region(x, Equilibrium::kDownUp));
  EXPECT_FALSE(in_catch_region(x, Equilibrium::kUpUp));
}

// The catch level is 0 at the equilibrium, wraps like the state error, and below 1 the LQR's
// input never saturates (the ellipsoid e'Pe <= c* lies within |K e| <= u_max) while just above
// 1 some states do: c* is the largest such level.
TEST(Lqr, CatchLevelOneIsTheLargestUnsaturatedEllipsoid) {
  const LqrController c = make();
  for (int i = 0; i < 4; ++i) {
    const auto ep = static_cast<Equilibrium>(i);
    const model::State x0 = model::equilibrium_state(ep);
    EXPECT_NEAR(c.catch_level(x0, ep), 0.0, 1e-12);
    model::State wrapped = x0;
    wrapped.alpha += kTwoPi;
    EXPECT_NEAR(c.catch_level(wrapped, ep), 0.0, 1e-9);
    double max_u_inside = 0, max_u_near = 0;
    unsigned seed = 12345u + i;
    auto uniform = [&](double a) {
      seed = seed * 1664525u + 1013904223u;
      return a * (2.0 * (seed >> 8) / double(1u << 24) - 1.0);
    };
    for (int k = 0; k < 200000; ++k) {
      model::State x = x0;
      const double s = 0.02 * (1 + k % 50);  // many scales, so that some land near level 1
      x.theta += uniform(10 * s), x.alpha += uniform(s), x.beta += uniform(s);
      x.dtheta += uniform(50 * s), x.dalpha += uniform(50 * s), x.dbeta += uniform(50 * s);
      const double level = c.catch_level(x, ep);
      const double u = std::abs((c.gain(ep) * state_error(x, ep))(0, 0));
      if (level < 1.0) max_u_inside = std::max(max_u_inside, u);
      if (level >= 1.0 && level < 1.05) max_u_near = std::max(max_u_near, u);
    }
    EXPECT_LE(max_u_inside, 50.0 + 1e-9) << "EP" << i;
    EXPECT_GT(max_u_near, 45.0) << "EP" << i;  // the bound is nearly reached just outside
  }
}

}  // namespace
}  // namespace rdip::control

#include <sched.h>

#include <thread>

#include "control/rt_loop.h"

namespace rdip::control {
namespace {

TEST(RtLoop, HistogramQuantilesAndTimerKeepTheSchedule) {
  DurationHistogram h;
  for (int i = 1; i <= 1000; ++i) h.add(i * 1000LL);  // 1 us .. 1 ms
  EXPECT_NEAR(static_cast<double>(h.quantile(0.5)), 500'500.0, 1500.0);
  EXPECT_NEAR(static_cast<double>(h.quantile(0.99)), 990'500.0, 1500.0);
  EXPECT_EQ(h.max(), 1'000'000);
  PeriodicTimer t(1'000'000);
  const std::int64_t start = monotonic_ns();
  for (int k = 0; k < 20; ++k) t.wait();
  const double ms = 1e-6 * static_cast<double>(monotonic_ns() - start);
  EXPECT_GE(ms, 19.0);
  EXPECT_LT(ms, 200.0);
}

// Pinning runs the calling thread on that CPU only (checked in a thread of its own, so the test
// process keeps its mask); a CPU that is not there is refused with a message naming it.
TEST(RtLoop, PinToCpuSetsTheThreadsAffinity) {
  std::thread t([] {
    ASSERT_TRUE(pin_to_cpu(0).ok());
    cpu_set_t set;
    ASSERT_EQ(sched_getaffinity(0, sizeof set, &set), 0);
    EXPECT_EQ(CPU_COUNT(&set), 1);
    EXPECT_TRUE(CPU_ISSET(0, &set));
    EXPECT_EQ(sched_getcpu(), 0);
  });
  t.join();
  const Status bad = pin_to_cpu(CPU_SETSIZE - 1);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("cpu 1023"), std::string::npos) << bad.message();
  EXPECT_FALSE(pin_to_cpu(-1).ok());
}

}  // namespace
}  // namespace rdip::control
