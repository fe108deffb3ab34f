// Conservation of the Jacobi integral, the power balance, and the negative control with the
// printed d2 (ERRATA.md), all against CVODE at tight tolerance.
#include "model/energy.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "model/simulate.h"

namespace rdip::model {
namespace {

SimOptions tight(double duration, double sample) {
  SimOptions o;
  o.integrator = Integrator::kCvode;
  o.cvode.rtol = 1e-13;
  o.cvode.atol = 1e-14;
  o.duration = duration;
  o.dt = sample;
  o.sample = sample;
  return o;
}

// Max over the run of |E(t) - E(0)| / |E(0)| at constant theta' (u = 0) without damping.
double jacobi_drift(const Coefficients& h, const State& x0) {
  auto traj = simulate(h, x0, {{0.0, 0.0}}, tight(10.0, 0.01));
  EXPECT_TRUE(traj.ok()) << traj.message();
  return traj.ok() ? model::jacobi_drift(h, x0, *traj) : INFINITY;
}

const State kStarts[] = {
    {0.0, 1.0, -0.5, 3.0, 2.0, -3.0},
    {0.2, 2.5, 1.0, -6.0, -1.0, 5.0},
    {-1.0, -0.4, 2.2, 7.0, 4.0, 0.0},
};

Coefficients undamped(bool printed_d2) {
  Params p;
  p.c1 = p.c2 = 0.0;
  Coefficients h = coefficients(p);
  h.printed_d2 = printed_d2;
  return h;
}

TEST(Energy, JacobiIntegralIsConservedAtConstantArmSpeed) {
  const Coefficients h = undamped(false);
  for (const State& x0 : kStarts) {
    const double drift = jacobi_drift(h, x0);
    RecordProperty("relative_drift", std::to_string(drift));
    EXPECT_LT(drift, 1e-9) << "from alpha=" << x0.alpha << " dtheta=" << x0.dtheta;
  }
}

// Negative control: the same test on the printed d2 must fail, or the test proves nothing.
TEST(Energy, PrintedD2BreaksConservation) {
  const Coefficients h = undamped(true);
  for (const State& x0 : kStarts) EXPECT_GT(jacobi_drift(h, x0), 1e-3) << "from alpha=" << x0.alpha;
}

// E(t) - E(0) = integral of (input power - damping loss), with a varying input and damping
// raised so that it matters. Power integrated by Simpson's rule between input jumps.
TEST(Energy, PowerBalanceWithInputAndDamping) {
  Params p;
  p.c1 = 2e-4;
  p.c2 = 1e-4;
  const Coefficients h = coefficients(p);
  const InputSignal input = {{0.0, 20.0}, {0.5, -35.0}, {1.0, 10.0}, {1.5, -5.0}};
  const double dt = 1e-4;  // sample step; 5000 samples per 0.5 s segment (even: Simpson)
  auto traj = simulate(h, {0.0, 0.4, -0.3, 1.0, 0.5, -1.0}, input, tight(2.0, dt));
  ASSERT_TRUE(traj.ok()) << traj.message();
  const auto& s = *traj;
  const long per_seg = 5000;
  double work = 0, loss = 0;
  for (std::size_t seg = 0; seg < 4; ++seg) {
    const double u = input[seg].u;
    for (long k = 0; k < per_seg; k += 2) {
      const std::size_t i = seg * per_seg + k;
      const PowerBalance a = power_balance(h, s[i].x, u), b = power_balance(h, s[i + 1].x, u),
                         c = power_balance(h, s[i + 2].x, u);
      work += dt / 3 * (a.input + 4 * b.input + c.input);
      loss += dt / 3 * (a.damping + 4 * b.damping + c.damping);
    }
  }
  const double de = jacobi_integral(h, s.back().x) - jacobi_integral(h, s.front().x);
  ASSERT_GT(loss, 1e-4 * std::abs(work));  // damping is not negligible in this run
  EXPECT_NEAR(de, work - loss, 1e-7 * std::abs(work)) << "work " << work << " loss " << loss;
  // And dropping the damping term breaks the balance (the check can fail).
  EXPECT_GT(std::abs(de - work), 100 * 1e-7 * std::abs(work));
}

}  // namespace
}  // namespace rdip::model
