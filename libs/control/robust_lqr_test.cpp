#include "control/robust_lqr.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "core/rng.h"

namespace rdip::control {
namespace {

using model::Equilibrium;

Discretization plant(const model::Params& p, Equilibrium ep) {
  return discretize(model::linearize(model::coefficients(p), model::equilibrium_state(ep), 0.0), 0.01);
}

// Plants with every parameter but g off by up to +-spread, from a seed the design does not use.
std::vector<model::Params> held_out_plants(int n, double spread) {
  Rng rng(5);
  std::vector<model::Params> out;
  for (int i = 0; i < n; ++i) {
    model::Params p;
    for (const auto& f : model::param_fields())
      if (f.kind != model::FieldKind::kGravity) p.*(f.member) *= rng.uniform(1 - spread, 1 + spread);
    out.push_back(p);
  }
  return out;
}

struct Counts {
  int unstable = 0, slow = 0;  // radius >= 1; a mode slower than 2 s
};

Counts count(const Gain& K, Equilibrium ep, const std::vector<model::Params>& plants) {
  Counts c;
  for (const auto& p : plants) {
    const Discretization d = plant(p, ep);
    const double rho = model::Matrix6(d.Ad - d.Bd * K).eigenvalues().cwiseAbs().maxCoeff();
    c.unstable += rho >= 1.0;
    c.slow += rho > std::exp(-0.01 / 2.0);
  }
  return c;
}

TEST(RobustLqr, HoldsMoreOfThePlantsAroundTheModelAtEp3) {
  LqrOptions o;
  auto classic = dlqr(plant(model::Params{}, Equilibrium::kUpUp), o);
  ASSERT_TRUE(classic) << classic.message();
  o.robust_spread = 0.1;
  auto robust = robust_gain(model::Params{}, Equilibrium::kUpUp, o, *classic);
  ASSERT_TRUE(robust) << robust.message();
  EXPECT_LT(robust->cost, robust->nominal_cost);
  EXPECT_LT(robust->worst_radius, 1.0);  // every design plant stable
  const auto plants = held_out_plants(1000, 0.1);
  const Counts before = count(classic->K, Equilibrium::kUpUp, plants), after = count(robust->K, Equilibrium::kUpUp, plants);
  // Measured: 4 unstable and 61 slow of 1000 with the classic gain, 1 and 23 with the robust
  // one; the test asks for at most half of each.
  EXPECT_GE(before.unstable, 2);
  EXPECT_GE(before.slow, 30);
  EXPECT_LE(2 * after.unstable, before.unstable);
  EXPECT_LE(2 * after.slow, before.slow);
  // Still the design model's LQR in the small: stable there with its cost-to-go.
  auto P = closed_loop_cost(plant(model::Params{}, Equilibrium::kUpUp), robust->K, o);
  ASSERT_TRUE(P) << P.message();
  EXPECT_TRUE(robust->P.isApprox(*P));
}

TEST(RobustLqr, TheCostsGradientMatchesFiniteDifferences) {
  LqrOptions o;
  o.robust_spread = 0.05;
  o.robust_samples = 8;
  for (int i = 0; i < 4; ++i) {
    const auto ep = static_cast<Equilibrium>(i);
    auto classic = dlqr(plant(model::Params{}, ep), o);
    ASSERT_TRUE(classic) << classic.message();
    Gain grad;
    auto f0 = robust_cost(model::Params{}, ep, o, *classic, classic->K, &grad);
    ASSERT_TRUE(f0) << f0.message();
    for (int j = 0; j < 6; ++j) {
      const double h = 1e-6 * std::max(1.0, std::abs(classic->K(j)));
      Gain kp = classic->K, km = classic->K;
      kp(j) += h, km(j) -= h;
      auto fp = robust_cost(model::Params{}, ep, o, *classic, kp), fm = robust_cost(model::Params{}, ep, o, *classic, km);
      ASSERT_TRUE(fp && fm);
      const double fd = (*fp - *fm) / (2 * h);
      EXPECT_NEAR(grad(j), fd, 1e-5 * std::max(1.0, std::abs(fd))) << "EP" << i << " K[" << j << "]";
    }
  }
}

TEST(RobustLqr, TheControllerKeepsTheClassicCatchRegion) {
  LqrOptions o;
  auto classic = LqrController::create(model::Params{}, o);
  o.robust_spread = 0.1;
  auto robust = LqrController::create(model::Params{}, o);
  ASSERT_TRUE(classic && robust);
  model::State x = model::equilibrium_state(Equilibrium::kUpUp);
  x.alpha += 0.05, x.dbeta -= 0.3;
  EXPECT_DOUBLE_EQ(robust->catch_level(x, Equilibrium::kUpUp), classic->catch_level(x, Equilibrium::kUpUp));
  EXPECT_FALSE(robust->gain(Equilibrium::kUpUp).isApprox(classic->gain(Equilibrium::kUpUp)));
  EXPECT_LT(robust->closed_loop_radius(Equilibrium::kUpUp), 1.0);
  // The same options give the same gains (the plants come from a fixed seed; the memo agrees).
  auto again = LqrController::create(model::Params{}, o);
  ASSERT_TRUE(again);
  EXPECT_EQ(again->gain(Equilibrium::kUpUp), robust->gain(Equilibrium::kUpUp));
}

TEST(RobustLqr, OptionsOutOfRangeAreNamed) {
  LqrOptions o;
  o.robust_spread = 0.6;
  o.robust_samples = 0;
  const auto p = o.validate();
  ASSERT_EQ(p.size(), 2u);
  EXPECT_NE(p[0].find("robust_spread"), std::string::npos);
  EXPECT_NE(p[1].find("robust_samples"), std::string::npos);
}

}  // namespace
}  // namespace rdip::control
