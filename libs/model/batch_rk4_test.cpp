#include "model/batch_rk4.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/constants.h"
#include "core/rng.h"
#include "model/fast_trig.h"

namespace rdip::model {
namespace {

TEST(FastTrig, MatchesStdWithinAFewUlp) {
  Rng rng(11);
  double worst = 0;
  for (int i = 0; i < 200000; ++i) {
    const double scale = i % 3 == 0 ? 4.0 : (i % 3 == 1 ? 100.0 : 1e5);
    const double x = rng.uniform(-scale, scale);
    double s, c;
    FastTrig::sincos(x, s, c);
    worst = std::max({worst, std::abs(s - std::sin(x)), std::abs(c - std::cos(x))});
  }
  EXPECT_LT(worst, 1e-15);
  for (double x : {0.0, -0.0, 1e-300, kPi, -kPi / 2}) {
    double s, c;
    FastTrig::sincos(x, s, c);
    EXPECT_NEAR(s, std::sin(x), 1e-16);
    EXPECT_NEAR(c, std::cos(x), 1e-16);
  }
  double s, c;
  FastTrig::sincos(NAN, s, c);
  EXPECT_TRUE(std::isnan(s) && std::isnan(c));
}

TEST(BatchRk4, FastKernelMatchesReferenceOverAnEpisode) {
  const Coefficients h = coefficients(Params{});
  Rng rng(5);
  const std::size_t n = 37;  // not a multiple of any SIMD width
  StateBatch fast(n), ref(n);
  std::vector<double> u(n);
  for (std::size_t i = 0; i < n; ++i) {
    const State x{rng.uniform(-3.14, 3.14), rng.uniform(-3.14, 3.14), rng.uniform(-3.14, 3.14),
                  rng.uniform(-7, 7), rng.uniform(-10, 10), rng.uniform(-20, 20)};
    fast.set(i, x);
    ref.set(i, x);
  }
  // 1 s of agent steps (100 x 10 ms) with random held inputs; chaos amplifies rounding, so the
  // tolerance grows with time: compare after 1 s.
  for (int k = 0; k < 100; ++k) {
    for (auto& v : u) v = rng.uniform(-50, 50);
    rk4_steps(h, fast, u.data(), 10, 1e-3);
    rk4_steps_reference(h, ref, u.data(), 10, 1e-3);
  }
  for (std::size_t i = 0; i < n; ++i) {
    const State a = fast.get(i), b = ref.get(i);
    EXPECT_NEAR(a.alpha, b.alpha, 1e-8) << i;
    EXPECT_NEAR(a.beta, b.beta, 1e-8) << i;
    EXPECT_NEAR(a.dbeta, b.dbeta, 1e-7) << i;
    EXPECT_NEAR(a.dtheta, b.dtheta, 1e-12) << i;  // integral of u: rounding only (FMA clones)
  }
}

TEST(BatchRk4, OneStepAgreesToRounding) {
  const Coefficients h = coefficients(Params{});
  StateBatch fast(1), ref(1);
  const State x{0.1, 2.0, -1.0, 3.0, -4.0, 5.0};
  fast.set(0, x);
  ref.set(0, x);
  const double u = 12.5;
  rk4_steps(h, fast, &u, 1, 1e-3);
  rk4_steps_reference(h, ref, &u, 1, 1e-3);
  EXPECT_NEAR(fast.get(0).dbeta, ref.get(0).dbeta, 1e-13);
  EXPECT_NEAR(fast.get(0).dalpha, ref.get(0).dalpha, 1e-13);
}

// Each system with coefficients of its own (the environment's parameter spread): the fast
// per-lane kernel agrees with the reference on every lane, and each lane follows its own
// coefficients (a kernel that used one lane's for all would be far off the others).
TEST(BatchRk4, PerSystemCoefficientsFollowEachSystemsOwn) {
  Rng rng(9);
  const std::size_t n = 37;
  CoefficientBatch hb(n);
  StateBatch fast(n), ref(n), shared(n);
  std::vector<double> u(n);
  for (std::size_t i = 0; i < n; ++i) {
    Params p;
    p.M2 *= 0.8 + 0.02 * static_cast<double>(i % 20);
    p.l1 *= 1.1 - 0.01 * static_cast<double>(i);
    hb.set(i, coefficients(p));
    EXPECT_EQ(hb.get(i).h4, coefficients(p).h4);
    const State x{0.1, 2.0, -1.0, 3.0, -4.0, 5.0};  // the same start everywhere
    fast.set(i, x), ref.set(i, x), shared.set(i, x);
  }
  for (int k = 0; k < 50; ++k) {
    for (auto& v : u) v = rng.uniform(-50, 50);
    rk4_steps(hb, fast, u.data(), 10, 1e-3);
    rk4_steps_reference(hb, ref, u.data(), 10, 1e-3);
    rk4_steps(hb.get(0), shared, u.data(), 10, 1e-3);
  }
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_NEAR(fast.get(i).alpha, ref.get(i).alpha, 1e-8) << i;
    EXPECT_NEAR(fast.get(i).dbeta, ref.get(i).dbeta, 1e-7) << i;
    if (i > 0) {
      EXPECT_GT(std::abs(fast.get(i).alpha - shared.get(i).alpha), 1e-6) << i;
    }
  }
  // Lane 0's own coefficients are the shared kernel's: the same to rounding.
  EXPECT_NEAR(fast.get(0).alpha, shared.get(0).alpha, 1e-9);
}

}  // namespace
}  // namespace rdip::model
