#include "core/constants.h"
#include "estimation/observer.h"
#include "estimation/compensated_difference.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>

#include "rig_protocol/encoders.h"

namespace rdip::estimation {
namespace {

constexpr double kDt = 1e-3;

double quantised(double angle, int per_rev) {
  return rig::counts_to_angle(rig::angle_to_counts(angle, per_rev), per_rev);
}

// What the rig's encoders read at x: theta, alpha, beta, each quantised to its encoder's counts.
std::array<double, 3> reading(const model::State& x, const rig::EncoderSpec& enc) {
  return {quantised(x.theta, enc.counts_theta), quantised(x.alpha, enc.counts_alpha), quantised(x.beta, enc.counts_beta)};
}

// The plant (its own parameters) swung by a chirp of arm acceleration from hanging down, read by
// the rig's encoders every 1 ms; returns the RMS error of the three rates of the observer and of
// the compensated difference (both on Table 2) and of the bridge's 10-sample backward
// difference, after the first 0.1 s.
struct RateErrors {
  double observer = 0, compensated = 0, difference = 0, max_pendulum_rate = 0;
};
RateErrors swing(const model::Params& plant, double bandwidth, double seconds = 4.0) {
  const model::Coefficients hp = model::coefficients(plant);
  StateObserver obs(model::coefficients(model::Params{}), ObserverConfig{bandwidth});
  const rig::EncoderSpec enc;
  CompensatedDifference comp(model::coefficients(model::Params{}), 10);
  rig::RateEstimator rt(10), ra(10), rb(10);
  model::State x{0.0, -kPi + 0.05, 0.0, 0.0, 0.0, 0.0};
  obs.reset(x);
  comp.reset(x);
  RateErrors out;
  double se_obs = 0, se_comp = 0, se_diff = 0;
  int n = 0;
  const int steps = static_cast<int>(seconds / kDt);
  for (int k = 1; k <= steps; ++k) {
    const double t = k * kDt;
    const double u = 40.0 * std::sin(kTwoPi * (1.0 + 0.5 * t) * t) - 2.0 * x.dtheta;
    x = model::rk4_step(hp, x, u, kDt);
    const std::array<double, 3> y = reading(x, enc);
    const model::State& e = obs.update(kDt, u, y[0], y[1], y[2]);
    const model::State& c = comp.update(kDt, u, y[0], y[1], y[2]);
    const std::int64_t ns = static_cast<std::int64_t>(k) * 1000000;
    const double d[3] = {rt.add(ns, y[0]), ra.add(ns, y[1]), rb.add(ns, y[2])};
    if (t < 0.1) continue;
    const double truth[3] = {x.dtheta, x.dalpha, x.dbeta};
    const double est[3] = {e.dtheta, e.dalpha, e.dbeta}, cest[3] = {c.dtheta, c.dalpha, c.dbeta};
    for (int j = 0; j < 3; ++j) {
      se_obs += (est[j] - truth[j]) * (est[j] - truth[j]);
      se_comp += (cest[j] - truth[j]) * (cest[j] - truth[j]);
      se_diff += (d[j] - truth[j]) * (d[j] - truth[j]);
    }
    out.max_pendulum_rate = std::max({out.max_pendulum_rate, std::abs(x.dalpha), std::abs(x.dbeta)});
    n += 3;
  }
  out.observer = std::sqrt(se_obs / n);
  out.compensated = std::sqrt(se_comp / n);
  out.difference = std::sqrt(se_diff / n);
  return out;
}

TEST(StateObserver, TracksASwingFarCloserThanTheBackwardDifference) {
  // Measured: observer 0.013, compensated 0.041, difference 0.58 rad/s RMS (observer.h).
  const RateErrors r = swing(model::Params{}, 200.0);
  EXPECT_GT(r.max_pendulum_rate, 10.0);  // a real swing, not a wobble at rest
  EXPECT_LT(r.observer, 0.05 * r.difference) << r.observer << " vs " << r.difference;
  EXPECT_LT(r.compensated, 0.15 * r.difference) << r.compensated << " vs " << r.difference;
}

TEST(StateObserver, StaysAheadOfTheDifferenceWithTheModelTenPercentOff) {
  model::Params plant;
  for (const model::FieldInfo& f : model::param_fields())
    if (f.kind == model::FieldKind::kMass || f.kind == model::FieldKind::kMoment) plant.*f.member *= 1.1;
  plant.l2 *= 0.9;
  // Measured: observer 0.078, compensated 0.059, difference 0.56 rad/s RMS; a slower observer
  // leans on the wrong model more.
  const RateErrors r = swing(plant, 200.0), slow = swing(plant, 50.0);
  EXPECT_GT(r.max_pendulum_rate, 10.0);
  EXPECT_LT(r.observer, 0.3 * r.difference) << r.observer << " vs " << r.difference;
  EXPECT_LT(r.compensated, 0.2 * r.difference) << r.compensated << " vs " << r.difference;
  EXPECT_GT(slow.observer, 2 * r.observer);
}

TEST(StateObserver, AWrongStartDecaysAtItsBandwidth) {
  // At rest hanging down (exact angles), the estimate starts 2 rad/s off on each pendulum.
  const model::Coefficients h = model::coefficients(model::Params{});
  const model::State rest{0.0, -kPi, 0.0, 0.0, 0.0, 0.0};
  StateObserver obs(h, ObserverConfig{100.0});
  model::State wrong = rest;
  wrong.dalpha = 2.0, wrong.dbeta = -2.0;
  obs.reset(wrong);
  for (int k = 0; k < 10; ++k) obs.update(kDt, 0.0, rest.theta, rest.alpha, rest.beta);
  const double after_10ms = obs.state().dalpha;
  for (int k = 0; k < 90; ++k) obs.update(kDt, 0.0, rest.theta, rest.alpha, rest.beta);
  // Critically damped at ω = 100 rad/s, a rate error e0 decays as e0 (1 + ωt) exp(-ωt):
  // 1.47 rad/s at 10 ms, 0.001 at 100 ms (sampling and the pendulums' own dynamics aside).
  EXPECT_NEAR(after_10ms, 2.0 * 2.0 * std::exp(-1.0), 0.15);
  EXPECT_LT(std::abs(obs.state().dalpha), 0.01);
  EXPECT_LT(std::abs(obs.state().dbeta), 0.01);
  // At 20 rad/s it is still 0.8 rad/s off at 100 ms.
  StateObserver slow(h, ObserverConfig{20.0});
  slow.reset(wrong);
  for (int k = 0; k < 100; ++k) slow.update(kDt, 0.0, rest.theta, rest.alpha, rest.beta);
  EXPECT_GT(std::abs(slow.state().dalpha), 0.5);
}

// A kick the model does not know (4 rad/s on alpha' at rest, hanging down): the compensated
// difference sees it in full after its window, as the plain difference does; the observer at
// 200 rad/s still misses a third of it then.
TEST(CompensatedDifference, SeesAKickInFullAfterItsWindowAsTheDifferenceDoes) {
  const model::Coefficients h = model::coefficients(model::Params{});
  const rig::EncoderSpec enc;
  model::State x{0.0, -kPi, 0.0, 0.0, 0.0, 0.0};
  CompensatedDifference comp(h, 10);
  StateObserver obs(h, ObserverConfig{});
  comp.reset(x);
  obs.reset(x);
  rig::RateEstimator ra(10);
  double c = 0, o = 0, d = 0;
  for (int k = 1; k <= 60; ++k) {
    if (k == 41) x.dalpha += 4.0;
    x = model::rk4_step(h, x, 0.0, kDt);
    const std::array<double, 3> y = reading(x, enc);
    c = comp.update(kDt, 0.0, y[0], y[1], y[2]).dalpha - x.dalpha;
    o = obs.update(kDt, 0.0, y[0], y[1], y[2]).dalpha - x.dalpha;
    d = ra.add(static_cast<std::int64_t>(k) * 1000000, y[1]) - x.dalpha;
    if (k == 50) {  // 10 samples after the kick
      EXPECT_LT(std::abs(c), 0.25);
      EXPECT_LT(std::abs(d), 0.35);
      EXPECT_GT(std::abs(o), 1.0);
    }
  }
}

TEST(CompensatedDifference, IsExactForAHeldInputAndPredictsUntilItsWindowIsFull) {
  // Exact angles; u = 50 from rest, then -40 from sample 15 on (a step inside the window): the
  // arm's rate (its acceleration is u, held over each sample) is exact at every sample; the
  // pendulum's (its acceleration changing as it swings) within 2e-3 rad/s, the midpoint rule's
  // error. The plain difference lags by ~u w Δt / 2 = 0.25 rad/s on the arm before the step.
  const model::Coefficients h = model::coefficients(model::Params{});
  model::State x{0.0, -kPi, 0.0, 0.0, 0.0, 0.0};
  CompensatedDifference comp(h, 10);
  comp.reset(x);
  for (int k = 1; k <= 40; ++k) {
    const double u = k < 15 ? 50.0 : -40.0;
    x = model::rk4_step(h, x, u, kDt);
    const model::State& e = comp.update(kDt, u, x.theta, x.alpha, x.beta);
    EXPECT_NEAR(e.dtheta, x.dtheta, 1e-9) << "sample " << k;
    EXPECT_NEAR(e.dalpha, x.dalpha, 2e-3) << "sample " << k;
  }
  const model::State before = comp.state();
  comp.update(0.0, 50.0, 9.0, 9.0, 9.0);
  EXPECT_EQ(comp.state().theta, before.theta);
}

TEST(StateObserver, PredictsExactlyWhenTheMeasurementAgrees) {
  // On the model's own trajectory with exact angles the innovation is zero: the estimate is the
  // model's RK4 trajectory, also across a sample interval of 3 ms (three sub-steps).
  const model::Coefficients h = model::coefficients(model::Params{});
  model::State x{0.1, 0.3, -0.2, 1.0, -2.0, 3.0};
  StateObserver obs(h, ObserverConfig{});
  obs.reset(x);
  for (int k = 0; k < 3; ++k) x = model::rk4_step(h, x, 5.0, kDt);
  const model::State& e = obs.update(3 * kDt, 5.0, x.theta, x.alpha, x.beta);
  EXPECT_NEAR(e.dalpha, x.dalpha, 1e-12);
  EXPECT_NEAR(e.dbeta, x.dbeta, 1e-12);
  // A repeated timestamp changes nothing.
  const model::State before = obs.state();
  obs.update(0.0, 5.0, 9.0, 9.0, 9.0);
  EXPECT_EQ(obs.state().alpha, before.alpha);
}

// Quiet holds (issue 26): at rest, hanging down, the default observer runs at its rest bandwidth;
// a kick the model does not know (4 rad/s on alpha') puts it at 200 rad/s from the first sample,
// so 10 samples later it is as close as the fixed 200 rad/s observer and far closer than one
// fixed at the rest bandwidth; 0.1 s after the innovations are small again it is at rest again.
TEST(StateObserver, RunsSlowAtRestAndFastFromTheFirstSampleOfAKick) {
  const model::Coefficients h = model::coefficients(model::Params{});
  const rig::EncoderSpec enc;
  model::State x{0.0, -kPi + 0.01, 0.0, 0.0, 0.0, 0.0};
  ObserverConfig fixed_fast, fixed_slow;
  fixed_fast.rest_bandwidth = 0;
  fixed_slow.bandwidth = fixed_slow.rest_bandwidth, fixed_slow.rest_bandwidth = 0;
  StateObserver obs(h, ObserverConfig{}), fast(h, fixed_fast), slow(h, fixed_slow);
  ASSERT_TRUE(obs.config().adaptive());
  ASSERT_FALSE(fast.config().adaptive());
  for (StateObserver* o : {&obs, &fast, &slow}) o->reset(x);
  double e_obs = 0, e_fast = 0, e_slow = 0;
  for (int k = 1; k <= 400; ++k) {
    if (k == 201) x.dalpha += 4.0;
    x = model::rk4_step(h, x, 0.0, kDt);
    const std::array<double, 3> y = reading(x, enc);
    e_obs = obs.update(kDt, 0.0, y[0], y[1], y[2]).dalpha - x.dalpha;
    e_fast = fast.update(kDt, 0.0, y[0], y[1], y[2]).dalpha - x.dalpha;
    e_slow = slow.update(kDt, 0.0, y[0], y[1], y[2]).dalpha - x.dalpha;
    if (k == 200) {
      EXPECT_FALSE(obs.fast()) << "at rest, 0.2 s after the start";
    }
    if (k == 201) {
      EXPECT_TRUE(obs.fast()) << "the kick's first sample";
    }
    if (k == 210) {
      EXPECT_LT(std::abs(e_obs), std::abs(e_fast) + 0.1) << e_obs << " vs the fixed 200 rad/s " << e_fast;
      EXPECT_GT(std::abs(e_slow), std::abs(e_obs) + 1.0) << e_slow << " vs " << e_obs;
    }
  }
  // The pendulum still swings (4 rad/s, no damping), but the model predicts it: at rest bandwidth.
  EXPECT_FALSE(obs.fast());
  EXPECT_LT(std::abs(e_obs), 0.05);
  // Its counts: every sample, the kick (by an angle, never by the arm, which stays at rest), and
  // the samples fast: the start's fast_hold, and the kick's at least.
  const ObserverCounts& n = obs.counts();
  EXPECT_EQ(n.samples, 400u);
  EXPECT_GE(n.by_angle, 1u);
  EXPECT_EQ(n.by_arm, 0u);
  EXPECT_GE(n.fast, 200u);
  EXPECT_LT(n.fast, 400u);
  EXPECT_EQ(fast.counts().samples, 0u) << "a fixed observer counts nothing";
}

// Rest is the arm's too: an arm turning faster than rest_arm_speed keeps the observer at its
// bandwidth even while the model predicts every angle; without the test (0) it goes slow, and
// once the arm stops it goes slow as well.
TEST(StateObserver, AnArmThatTurnsIsNotAtRest) {
  const model::Coefficients h = model::coefficients(model::Params{});
  const rig::EncoderSpec enc;
  ObserverConfig no_test;
  no_test.rest_arm_speed = 0;
  StateObserver obs(h, ObserverConfig{}), plain(h, no_test);
  model::State x{0.0, -kPi, 0.0, 0.5, 0.0, 0.0};  // the arm at 0.5 rad/s, the pendulums hanging
  for (StateObserver* o : {&obs, &plain}) o->reset(x);
  for (int k = 1; k <= 600; ++k) {
    const double u = k > 300 ? -0.5 / 0.05 * (k <= 350) : 0.0;  // from 0.3 s: stopped over 50 ms
    x = model::rk4_step(h, x, u, kDt);
    const std::array<double, 3> y = reading(x, enc);
    obs.update(kDt, u, y[0], y[1], y[2]);
    plain.update(kDt, u, y[0], y[1], y[2]);
    if (k == 300) {
      EXPECT_TRUE(obs.fast()) << "the arm at " << obs.state().dtheta << " rad/s";
      EXPECT_FALSE(plain.fast());
    }
  }
  EXPECT_LT(std::abs(x.dtheta), 1e-9);
  EXPECT_FALSE(obs.fast()) << "the arm stopped 0.25 s ago";
  EXPECT_GE(obs.counts().by_arm, 250u);
  EXPECT_EQ(plain.counts().by_arm, 0u);
}

// With the dead zone (the default, 0.5 counts about the count's middle) a prediction that lies in
// the count the encoder reports is not corrected; one outside it only by how far it lies outside.
TEST(StateObserver, DeadZoneCorrectsOnlyAPredictionOutsideTheReportedCount) {
  const model::Coefficients h = model::coefficients(model::Params{});
  const rig::EncoderSpec enc;
  const double q = kTwoPi / enc.counts_beta;
  ObserverConfig c;
  c.rest_bandwidth = 0;  // one gain throughout
  StateObserver obs(h, c);
  const model::State rest{0.0, -kPi, 0.3 * q, 0.0, 0.0, 0.0};  // beta 0.3 counts into count 0
  obs.reset(rest);
  const model::State p = obs.predict(kDt, 0.0);
  obs.correct(kDt, p, 0.0, -kPi, 0.0);  // the encoder reports count 0: [0, q)
  EXPECT_EQ(obs.state().beta, p.beta);
  EXPECT_EQ(obs.state().dbeta, p.dbeta);
  obs.reset(rest);
  obs.correct(kDt, p, 0.0, -kPi, q);  // count 1: [q, 2q), the prediction 0.7 counts below it
  const double l = 1.0 - std::exp(-2 * c.bandwidth * kDt);
  EXPECT_NEAR(obs.state().beta - p.beta, l * (q - p.beta), 1e-12);
  // Without it, the innovation is from the count's edge, as before.
  c.dead_zone = 0;
  StateObserver plain(h, c);
  plain.reset(rest);
  plain.correct(kDt, p, 0.0, -kPi, 0.0);
  EXPECT_NEAR(plain.state().beta - p.beta, -l * p.beta, 1e-12);
}

TEST(ObserverConfig, RefusesBadValuesAndSaysWhich) {
  EXPECT_TRUE(ObserverConfig{}.validate().empty());
  ObserverConfig c;
  c.bandwidth = 0;
  c.max_step = 0.5;
  const auto p = c.validate();
  ASSERT_EQ(p.size(), 2u);
  EXPECT_NE(p[0].find("observer_bandwidth must be in (0, 2000] rad/s, got 0"), std::string::npos);
  EXPECT_NE(p[1].find("observer_max_step must be in (0, 0.01] s, got 0.5"), std::string::npos);
  ObserverConfig r;
  r.rest_bandwidth = -1, r.fast_counts = 0, r.fast_hold = 11, r.dead_zone = -0.5, r.resolution[2] = 2;
  r.rest_arm_speed = -0.1;
  const auto q = r.validate();
  ASSERT_EQ(q.size(), 6u);
  EXPECT_NE(q[0].find("observer_rest_bandwidth must be in [0, 2000] rad/s (0: off), got -1"), std::string::npos);
  EXPECT_NE(q[1].find("observer_fast_counts must be in (0, 10000] counts, got 0"), std::string::npos);
  EXPECT_NE(q[2].find("observer_dead_zone must be in [0, 10] counts, got -0.5"), std::string::npos);
  EXPECT_NE(q[3].find("observer_rest_arm_speed must be in [0, 100] rad/s (0: off), got -0.1"), std::string::npos);
  EXPECT_NE(q[4].find("observer_fast_hold must be in [0, 10] s, got 11"), std::string::npos);
  EXPECT_NE(q[5].find("observer_resolution[2] must be in [0, 1) rad per count (0: exact), got 2"), std::string::npos);
}

}  // namespace
}  // namespace rdip::estimation
