#include "model/linearize.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <vector>

namespace rdip::model {
namespace {

const Coefficients kH = coefficients(Params{});

TEST(Linearize, MatchesCentralDifferences) {
  const State states[] = {{0.3, 0.7, -1.2, 2.5, -3.0, 4.0}, {0, 0, 0, 0, 0, 0}, {1, -3, 2, -5, 8, -12}};
  for (const State& x : states) {
    const double u = 13.0;
    const Linearization lin = linearize(kH, x, u);
    const Vector6 x0 = to_vector(x);
    for (int j = 0; j < 7; ++j) {
      const double eps = 1e-6;
      Vector6 xp = x0, xm = x0;
      double up = u, um = u;
      if (j < 6) xp[j] += eps, xm[j] -= eps;
      else up += eps, um -= eps;
      const Vector6 fd = (to_vector(derivative(kH, to_state(xp), up)) -
                          to_vector(derivative(kH, to_state(xm), um))) / (2 * eps);
      const Vector6 col = j < 6 ? Vector6(lin.A.col(j)) : lin.B;
      EXPECT_LT((col - fd).cwiseAbs().maxCoeff(), 1e-6 * (1 + fd.cwiseAbs().maxCoeff())) << "column " << j;
    }
  }
}

// Eigenvalues of A at each equilibrium, sorted by real part then imaginary part.
std::vector<std::complex<double>> eigenvalues(Equilibrium ep) {
  const Linearization lin = linearize(kH, equilibrium_state(ep), 0.0);
  Eigen::EigenSolver<Matrix6> es(lin.A);
  std::vector<std::complex<double>> ev(es.eigenvalues().data(), es.eigenvalues().data() + 6);
  return ev;
}

int count_unstable(const std::vector<std::complex<double>>& ev) {
  return static_cast<int>(std::count_if(ev.begin(), ev.end(), [](auto z) { return z.real() > 1e-6; }));
}
bool has_real_pair(const std::vector<std::complex<double>>& ev, double magnitude, double tol) {
  int hits = 0;
  for (auto z : ev)
    if (std::abs(z.imag()) < 1e-9 && std::abs(std::abs(z.real()) - magnitude) < tol) ++hits;
  return hits == 2;
}
bool has_imaginary_pair(const std::vector<std::complex<double>>& ev, double magnitude, double tol) {
  int hits = 0;
  for (auto z : ev)
    if (std::abs(z.real()) < 5e-3 && std::abs(std::abs(z.imag()) - magnitude) < tol) ++hits;
  return hits == 2;
}

// ERRATA.md: EP0 +-13.46j, +-5.84j; EP1 and EP2 one unstable pair (+-8.44, +-9.31);
// EP3 two (+-5.84, +-13.46); theta adds a double zero. Damping shifts real parts by ~1e-3.
TEST(Linearize, EigenvalueFactsOfTheErrata) {
  const auto ep0 = eigenvalues(Equilibrium::kDownDown);
  EXPECT_EQ(count_unstable(ep0), 0);
  EXPECT_TRUE(has_imaginary_pair(ep0, 13.46, 0.01));
  EXPECT_TRUE(has_imaginary_pair(ep0, 5.84, 0.01));
  const auto ep1 = eigenvalues(Equilibrium::kDownUp);
  EXPECT_EQ(count_unstable(ep1), 1);
  EXPECT_TRUE(has_real_pair(ep1, 8.44, 0.01));
  const auto ep2 = eigenvalues(Equilibrium::kUpDown);
  EXPECT_EQ(count_unstable(ep2), 1);
  EXPECT_TRUE(has_real_pair(ep2, 9.31, 0.01));
  const auto ep3 = eigenvalues(Equilibrium::kUpUp);
  EXPECT_EQ(count_unstable(ep3), 2);
  EXPECT_TRUE(has_real_pair(ep3, 5.84, 0.01));
  EXPECT_TRUE(has_real_pair(ep3, 13.46, 0.01));
  for (const auto* ev : {&ep0, &ep1, &ep2, &ep3}) {
    const int zeros = static_cast<int>(std::count_if(ev->begin(), ev->end(), [](auto z) { return std::abs(z) < 1e-9; }));
    EXPECT_EQ(zeros, 2);
  }
}

// All four equilibria are controllable through u (Kalman rank 6 on the 6x6 system).
TEST(Linearize, EveryEquilibriumIsControllable) {
  for (int e = 0; e < 4; ++e) {
    const Linearization lin = linearize(kH, equilibrium_state(static_cast<Equilibrium>(e)), 0.0);
    Matrix6 C;
    Vector6 col = lin.B;
    for (int i = 0; i < 6; ++i) {
      C.col(i) = col;
      col = lin.A * col;
    }
    // Full rank: the smallest singular value above 1e-10 of the largest.
    const Vector6 sv = Eigen::JacobiSVD<Matrix6>(C).singularValues();
    EXPECT_GT(sv(5), 1e-10 * sv(0)) << "EP" << e;
  }
}

}  // namespace
}  // namespace rdip::model
