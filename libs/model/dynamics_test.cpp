#include "core/constants.h"
#include "model/dynamics.h"

#include <gtest/gtest.h>

#include <cmath>

namespace rdip::model {
namespace {


TEST(Dynamics, EachEquilibriumIsAFixedPoint) {
  const Coefficients h = coefficients(Params{});
  for (int e = 0; e < 4; ++e) {
    const State x = equilibrium_state(static_cast<Equilibrium>(e));
    const State dx = derivative(h, x, 0.0);
    for (double v : {dx.theta, dx.alpha, dx.beta, dx.dtheta, dx.dalpha, dx.dbeta})
      EXPECT_NEAR(v, 0.0, 1e-13) << "EP" << e;
  }
}

// The mirror symmetry that rdip-lab distill --mirror relies on (policy::mirror_coordinates): Eq. (6)
// is odd in (state, u), so the mirror image of a solution is a solution.
TEST(Dynamics, IsOddInStateAndInput) {
  const Coefficients h = coefficients(Params{});
  const State x{0.7, -2.1, 1.3, 3.0, -5.0, 8.0};
  const State m{-x.theta, -x.alpha, -x.beta, -x.dtheta, -x.dalpha, -x.dbeta};
  const State a = rk4_step(h, x, 17.0, 1e-3), b = rk4_step(h, m, -17.0, 1e-3);
  EXPECT_NEAR(a.theta, -b.theta, 1e-12);
  EXPECT_NEAR(a.alpha, -b.alpha, 1e-12);
  EXPECT_NEAR(a.beta, -b.beta, 1e-12);
  EXPECT_NEAR(a.dtheta, -b.dtheta, 1e-12);
  EXPECT_NEAR(a.dalpha, -b.dalpha, 1e-12);
  EXPECT_NEAR(a.dbeta, -b.dbeta, 1e-12);
}

TEST(Dynamics, TargetsAreTable3) {
  EXPECT_EQ(target_angles(Equilibrium::kDownDown).alpha, -kPi);
  EXPECT_EQ(target_angles(Equilibrium::kDownDown).beta, 0.0);
  EXPECT_EQ(target_angles(Equilibrium::kDownUp).beta, -kPi);
  EXPECT_EQ(target_angles(Equilibrium::kUpDown).alpha, 0.0);
  EXPECT_EQ(target_angles(Equilibrium::kUpDown).beta, -kPi);
  EXPECT_EQ(target_angles(Equilibrium::kUpUp).alpha, 0.0);
}

// Scalar form of Eq. (5) against solving Eq. (4) directly with the matrices of Eq. (2).
TEST(Dynamics, MatchesTheMatrixFormOfEq4) {
  const Params p;
  const Coefficients h = coefficients(p);
  const State x{0.3, 0.7, -1.2, 2.5, -3.0, 4.0};
  const double u = 17.0;
  const double a = x.alpha, b = x.beta;
  const double n1 = h.h1 * std::cos(a) + h.h2 * std::cos(a + b), n2 = h.h2 * std::cos(a + b);
  const double m11 = h.h3 + h.h6 + 2 * h.h4 * std::cos(b), m12 = h.h6 + h.h4 * std::cos(b), m22 = h.h6;
  const double w2 = x.dtheta * x.dtheta;
  const double d1 = -h.h4 * std::sin(b) * (2 * x.dalpha * x.dbeta + x.dbeta * x.dbeta) -
                    h.h5 * std::sin(a) - h.h7 * std::sin(a + b) + h.c1 * x.dalpha -
                    w2 * (0.5 * h.h8 * std::sin(2 * a) + h.h4 * std::sin(2 * a + b) +
                          0.5 * h.h9 * std::sin(2 * a + 2 * b));
  const double d2 = h.h4 * std::sin(b) * x.dalpha * x.dalpha - h.h7 * std::sin(a + b) +
                    h.c2 * x.dbeta -
                    w2 * (0.5 * h.h9 * std::sin(2 * a + 2 * b) +
                          0.5 * h.h4 * (std::sin(2 * a + b) - std::sin(b)));
  const double r1 = -(n1 * u + d1), r2 = -(n2 * u + d2);
  const double det = m11 * m22 - m12 * m12;
  const double dda = (m22 * r1 - m12 * r2) / det, ddb = (-m12 * r1 + m11 * r2) / det;
  const State dx = derivative(h, x, u);
  EXPECT_NEAR(dx.dalpha, dda, 1e-11 * std::abs(dda));
  EXPECT_NEAR(dx.dbeta, ddb, 1e-11 * std::abs(ddb));
  EXPECT_EQ(dx.dtheta, u);
  EXPECT_EQ(dx.alpha, x.dalpha);
}

TEST(Dynamics, PrintedD2DiffersOnlyWhenTheArmTurns) {
  Coefficients h = coefficients(Params{});
  Coefficients hp = h;
  hp.printed_d2 = true;
  const State still{0, 0.7, -1.2, 0.0, 1.0, 2.0};
  EXPECT_EQ(derivative(h, still, 3.0).dbeta, derivative(hp, still, 3.0).dbeta);
  const State turning{0, 0.7, -1.2, 5.0, 1.0, 2.0};
  EXPECT_GT(std::abs(derivative(h, turning, 3.0).dbeta - derivative(hp, turning, 3.0).dbeta), 1e-3);
}

TEST(Dynamics, WrapAngle) {
  EXPECT_NEAR(wrap_angle(3 * kPi + 0.1), -kPi + 0.1, 1e-12);
  EXPECT_NEAR(wrap_angle(-0.5), -0.5, 1e-15);
  EXPECT_NEAR(wrap_angle(-2 * kPi - 0.5), -0.5, 1e-12);
  EXPECT_GE(wrap_angle(kPi), -kPi);
  EXPECT_LT(wrap_angle(kPi), kPi);
}

}  // namespace
}  // namespace rdip::model
