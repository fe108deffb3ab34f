// BatchEnv on the deployed path and with domain randomisation (EnvOptions::encoders,
// latency_steps, param_spread, field_spread): batch_env_test.cpp has the rest.
#include "env/batch_env.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/constants.h"
#include "env/batch_env_test_util.h"
#include "env/reward.h"
#include "estimation/compensated_difference.h"
#include "estimation/observer.h"
#include "rig_protocol/encoders.h"

namespace rdip::env {
namespace {

using model::Equilibrium;
using model::State;

using test::make;

double on_grid(double angle, int per_rev) { return angle * per_rev / (2 * kPi); }

// Angles are the encoders' counts in radians and rates are the bridge's estimator fed with them
// every 1 ms (substeps = 1: every sample is an agent step here), primed at the start with the
// samples of the start state moving at its own rates. The reward stays on the true state.
TEST(BatchEnv, EncodersQuantiseAnglesAndEstimateRatesLikeTheBridge) {
  EnvOptions o;
  o.substeps = 1;
  o.encoders = rig_encoders();
  EXPECT_EQ(o.encoders.rates, RateEstimate::kObserver);  // the bridge's default
  o.encoders.rates = RateEstimate::kDifference;           // its --rate-estimator difference
  BatchEnv env = make(o, 2);
  const State x0{0.3, -2.0, 1.5, 4.0, -6.0, 9.0};
  env.reset_to(1, x0, Equilibrium::kUpUp);
  const int counts[3] = {20000, 8192, 4096};
  auto q = [](double a, int c) { return rig::counts_to_angle(rig::angle_to_counts(a, c), c); };
  rig::RateEstimator est[3] = {rig::RateEstimator(10), rig::RateEstimator(10), rig::RateEstimator(10)};
  const double a0[3] = {x0.theta, x0.alpha, x0.beta}, v0[3] = {x0.dtheta, x0.dalpha, x0.dbeta};
  for (int j = 0; j < 3; ++j)
    for (int k = -10; k <= 0; ++k) est[j].add(k * 1'000'000LL, q(a0[j] + v0[j] * k * 1e-3, counts[j]));
  StepOutput out;
  const float act[2] = {0.0f, 0.4f};
  int off_grid_truth = 0;
  for (int k = 1; k <= 300; ++k) {
    env.step(act, out);
    ASSERT_EQ(out.end[1], EndReason::kNone) << k;
    const State x = env.state(1), m = env.measured(1);
    const double a[3] = {x.theta, x.alpha, x.beta}, ma[3] = {m.theta, m.alpha, m.beta};
    const double mv[3] = {m.dtheta, m.dalpha, m.dbeta};
    for (int j = 0; j < 3; ++j) {
      const double g = on_grid(ma[j], counts[j]);
      EXPECT_NEAR(g, std::round(g), 1e-6) << "axis " << j << " step " << k;
      EXPECT_LE(std::abs(ma[j] - a[j]), 2 * kPi / counts[j]) << "axis " << j;
      const double qa = q(a[j], counts[j]);
      EXPECT_EQ(ma[j], qa) << "axis " << j << " step " << k;
      EXPECT_EQ(mv[j], est[j].add(k * 1'000'000LL, qa)) << "axis " << j << " step " << k;
      if (ma[j] != a[j]) ++off_grid_truth;
    }
    const float* ob = out.next_obs.data() + 10;
    EXPECT_NEAR(ob[2], std::sin(m.alpha), 1e-6);
    EXPECT_NEAR(ob[3], std::cos(m.alpha), 1e-6);
    EXPECT_EQ(ob[7], static_cast<float>(m.dalpha));
    EXPECT_NEAR(out.reward[1], reward(x, 0.4 * 50, Equilibrium::kUpUp, RewardForm::kCorrected), 1e-6);
  }
  EXPECT_GT(off_grid_truth, 800);  // the true state is (almost) never on the grid
  // Without encoders the same instance sees the true state.
  BatchEnv exact = make(EnvOptions{}, 1);
  exact.reset_to(0, x0, Equilibrium::kUpUp);
  EXPECT_EQ(exact.measured(0).alpha, x0.alpha);
  EXPECT_EQ(exact.measured(0).dbeta, x0.dbeta);
}

// The encoders are read every physics step, not every agent step: one 10 ms agent step sees
// what ten 1 ms agent steps see. A count of 0 keeps that axis exact.
TEST(BatchEnv, EncodersAreReadEveryMillisecondAndZeroCountsAreExact) {
  for (RateEstimate rates : {RateEstimate::kDifference, RateEstimate::kCompensated, RateEstimate::kObserver}) {
    EnvOptions o;
    o.encoders = rig_encoders();
    o.encoders.rates = rates;
    o.encoders.counts_beta = 0;
    o.encoders.rate_window = 5;
    EnvOptions fine = o;
    fine.substeps = 1;
    BatchEnv a = make(o, 1), b = make(fine, 1);
    const State x0{0.0, -3.0, 0.5, 1.0, 2.0, -3.0};
    a.reset_to(0, x0, Equilibrium::kDownDown);
    b.reset_to(0, x0, Equilibrium::kDownDown);
    StepOutput out;
    const float act = -0.7f;
    const std::string name = rate_estimate_name(rates);
    for (int k = 0; k < 20; ++k) {
      a.step(&act, out);
      for (int j = 0; j < 10; ++j) b.step(&act, out);
      const State ma = a.measured(0), mb = b.measured(0);
      EXPECT_EQ(ma.alpha, mb.alpha) << name << " " << k;
      EXPECT_EQ(ma.dalpha, mb.dalpha) << name << " " << k;
      EXPECT_EQ(ma.dtheta, mb.dtheta) << name << " " << k;
      EXPECT_EQ(ma.beta, a.state(0).beta) << name << " " << k;  // exact axis
      EXPECT_EQ(ma.dbeta, a.state(0).dbeta) << name << " " << k;
      EXPECT_NE(ma.dalpha, a.state(0).dalpha) << name << " " << k;  // estimated axis
    }
  }
}

// latency_steps = k: each agent step is driven for its first k ms by the previous action (0 at
// an episode's start) and then by the new one: the same trajectory as 1 ms steps with the
// actions applied k steps later.
TEST(BatchEnv, LatencyHoldsThePreviousActionForTheFirstSteps) {
  for (int k : {1, 2, 7}) {
    EnvOptions o;
    o.latency_steps = k;
    EnvOptions fine;
    fine.substeps = 1;
    BatchEnv a = make(o, 3), b = make(fine, 3);
    const State x0{0.1, 0.2, -0.1, 0.5, -1.0, 2.0};
    StepOutput out;
    std::vector<float> now(3, 0.0f), before(3, 0.0f);
    for (int episode = 0; episode < 2; ++episode) {  // the second starts after actions were held
      for (int i = 0; i < 3; ++i) a.reset_to(i, x0, Equilibrium::kUpUp), b.reset_to(i, x0, Equilibrium::kUpUp);
      std::fill(before.begin(), before.end(), 0.0f);
      for (int step = 0; step < 30; ++step) {
        for (int i = 0; i < 3; ++i) now[i] = std::sin(0.7f * step + i + episode);
        a.step(now.data(), out);
        for (int ms = 0; ms < 10; ++ms) b.step(ms < k ? before.data() : now.data(), out);
        before = now;
        for (int i = 0; i < 3; ++i) {
          const State xa = a.state(i), xb = b.state(i);
          ASSERT_EQ(xa.theta, xb.theta) << "k " << k << " episode " << episode << " step " << step;
          ASSERT_EQ(xa.alpha, xb.alpha) << "k " << k << " episode " << episode << " step " << step;
          ASSERT_EQ(xa.dbeta, xb.dbeta) << "k " << k << " episode " << episode << " step " << step;
        }
      }
    }
    // And not the trajectory without latency.
    BatchEnv c = make(EnvOptions{}, 3);
    for (int i = 0; i < 3; ++i) c.reset_to(i, x0, Equilibrium::kUpUp);
    for (int step = 0; step < 30; ++step) {
      for (int i = 0; i < 3; ++i) now[i] = std::sin(0.7f * step + i + 1);
      c.step(now.data(), out);
    }
    EXPECT_NE(c.state(0).dtheta, a.state(0).dtheta) << k;
  }
}

// set_held_action: a restarted episode holds the given action over the first latency_steps (a
// controller's plan from a running rig's state), as if it had been applied the step before.
TEST(BatchEnv, SetHeldActionIsWhatTheFirstLatencyStepsApply) {
  EnvOptions o;
  o.latency_steps = 3;
  EnvOptions fine;
  fine.substeps = 1;
  BatchEnv a = make(o, 1), b = make(fine, 1), c = make(EnvOptions{}, 1);
  const State x0{0.1, 0.2, -0.1, 0.5, -1.0, 2.0};
  a.reset_to(0, x0, Equilibrium::kUpUp), b.reset_to(0, x0, Equilibrium::kUpUp), c.reset_to(0, x0, Equilibrium::kUpUp);
  a.set_held_action(0, -0.5);
  c.set_held_action(0, -0.5);  // no latency: nothing is held
  StepOutput out;
  float now = 0.25f, held = -0.5f;  // (exact in float and double)
  a.step(&now, out);
  for (int ms = 0; ms < 10; ++ms) b.step(ms < 3 ? &held : &now, out);
  EXPECT_EQ(a.state(0).dtheta, b.state(0).dtheta);
  EXPECT_EQ(a.state(0).alpha, b.state(0).alpha);
  c.step(&now, out);
  EXPECT_NEAR(c.state(0).dtheta, x0.dtheta + 0.25 * 50 * 0.01, 1e-12);
}

// field_spread: a parameter's own spread where wider than param_spread, the others at
// param_spread's (0 here: nominal), and with every field_spread 0 the draws are param_spread's.
TEST(BatchEnv, FieldSpreadWidensOnlyItsOwnParameter) {
  EnvOptions o;
  o.episode_steps = 1;
  o.seed = 9;
  const auto& fields = model::param_fields();
  const std::size_t l1 = static_cast<std::size_t>(
      std::find_if(fields.begin(), fields.end(), [](const model::FieldInfo& f) { return f.name == "L1"; }) - fields.begin());
  o.field_spread[l1] = 0.2;
  ASSERT_TRUE(o.spreads());
  BatchEnv env = make(o, 2);
  StepOutput out;
  std::vector<float> zeros(2, 0.0f);
  const model::Params nominal;
  double lo = 2, hi = 0;
  for (int k = 0; k < 300; ++k, env.step(zeros.data(), out))
    for (int i = 0; i < 2; ++i) {
      const model::Params p = env.params(i);
      lo = std::min(lo, p.L1 / nominal.L1), hi = std::max(hi, p.L1 / nominal.L1);
      for (std::size_t f = 0; f < fields.size(); ++f) {
        if (f == l1) continue;
        ASSERT_EQ(p.*fields[f].member, nominal.*fields[f].member) << fields[f].name;
      }
    }
  EXPECT_LT(lo, 0.82);
  EXPECT_GT(hi, 1.18);
  EXPECT_GE(lo, 0.8 - 1e-12);
  EXPECT_LE(hi, 1.2 + 1e-12);
  // Below param_spread it changes nothing: the same draws as param_spread alone.
  EnvOptions a, b;
  a.episode_steps = b.episode_steps = 1;
  a.param_spread = b.param_spread = 0.1;
  b.field_spread[l1] = 0.05;
  BatchEnv ea = make(a, 2), eb = make(b, 2);
  for (int k = 0; k < 20; ++k, ea.step(zeros.data(), out), eb.step(zeros.data(), out))
    ASSERT_EQ(ea.params(1).L1, eb.params(1).L1) << k;
  EnvOptions bad;
  bad.field_spread[0] = 1.0;
  EXPECT_FALSE(bad.validate().empty());
}

// param_spread: every episode each parameter but g is its nominal value times U(1 - s, 1 + s),
// a new draw every episode and for every instance, reproducible by seed, and the physics runs
// on the instance's own parameters.
TEST(BatchEnv, ParamSpreadDrawsEachEpisodeWithinTheRangeBySeed) {
  EnvOptions o;
  o.episode_steps = 1;  // a new episode every step
  o.param_spread = 0.1;
  o.seed = 5;
  const model::Params nominal;
  auto trace = [&](const EnvOptions& opt) {
    BatchEnv env = make(opt, 4);
    StepOutput out;
    std::vector<float> zeros(4, 0.0f);
    std::vector<model::Params> seen;
    for (int k = 0; k < 200; ++k, env.step(zeros.data(), out))
      for (int i = 0; i < 4; ++i) seen.push_back(env.params(i));
    return seen;
  };
  const auto seen = trace(o);
  double lo = 2, hi = 0;
  for (const model::FieldInfo& f : model::param_fields())
    for (const model::Params& p : seen) {
      if (f.kind == model::FieldKind::kGravity) {
        EXPECT_EQ(p.*f.member, nominal.*f.member);
        continue;
      }
      const double ratio = p.*f.member / (nominal.*f.member);
      ASSERT_GE(ratio, 0.9 - 1e-12) << f.name;
      ASSERT_LE(ratio, 1.1 + 1e-12) << f.name;
      lo = std::min(lo, ratio), hi = std::max(hi, ratio);
    }
  EXPECT_LT(lo, 0.901);
  EXPECT_GT(hi, 1.099);
  for (std::size_t k = 4; k < seen.size(); ++k) EXPECT_NE(seen[k].M1, seen[k - 4].M1) << k;  // per episode
  EXPECT_NE(seen[0].M1, seen[1].M1);                                                      // per instance
  const auto again = trace(o);
  for (std::size_t k = 0; k < seen.size(); ++k) ASSERT_EQ(seen[k].l2, again[k].l2) << k;
  o.seed = 6;
  EXPECT_NE(trace(o)[0].l2, seen[0].l2);

  // The physics is the instance's own: the same as an environment with those parameters fixed.
  EnvOptions spread;
  spread.param_spread = 0.1;
  BatchEnv a = make(spread, 3);
  const State x0{0.0, 0.3, -0.2, 0.0, 1.0, 0.0};
  a.reset_to(2, x0, Equilibrium::kUpUp);
  EnvOptions fixed;
  fixed.params = a.params(2);
  BatchEnv b = make(fixed, 3);
  b.reset_to(2, x0, Equilibrium::kUpUp);
  StepOutput out;
  const float act[3] = {0.2f, 0.2f, 0.2f};
  for (int k = 0; k < 50; ++k) a.step(act, out), b.step(act, out);
  EXPECT_NEAR(a.state(2).alpha, b.state(2).alpha, 1e-9);
  EXPECT_GT(std::abs(a.state(2).alpha - a.state(0).alpha), 1e-6);
  // reset_to starts a new episode (new parameters); set_state does not.
  const model::Params before = a.params(2);
  a.set_state(2, x0);
  EXPECT_EQ(a.params(2).M2, before.M2);
  EXPECT_EQ(a.episode_step(2), 50);
  a.reset_to(2, x0, Equilibrium::kUpUp);
  EXPECT_NE(a.params(2).M2, before.M2);
}

// All three options on: a snapshot resumes the same episodes (parameters, held actions and the
// estimators' histories included).
TEST(BatchEnv, SnapshotResumesWithTheDeployedPathOptions) {
  for (RateEstimate rates : {RateEstimate::kDifference, RateEstimate::kCompensated, RateEstimate::kObserver}) {
    SCOPED_TRACE(rate_estimate_name(rates));
    EnvOptions o;
    o.seed = 4;
    o.episode_steps = 30;
    o.encoders = rig_encoders();
    o.encoders.rates = rates;
    o.latency_steps = 2;
    o.param_spread = 0.1;
    BatchEnv a = make(o, 3), b = make(o, 3);
    StepOutput oa, ob;
    std::vector<float> act(3);
    for (int k = 0; k < 45; ++k) {
      for (int i = 0; i < 3; ++i) act[i] = std::sin(0.3f * k + i);
      a.step(act.data(), oa);
    }
    BinaryWriter w;
    a.save(w);
    BinaryReader r(w.bytes());
    ASSERT_TRUE(b.load(r).ok());
    for (int k = 0; k < 60; ++k) {
      for (int i = 0; i < 3; ++i) act[i] = std::cos(0.2f * k + i);
      a.step(act.data(), oa);
      b.step(act.data(), ob);
      ASSERT_EQ(oa.next_obs, ob.next_obs) << k;
      ASSERT_EQ(oa.reward, ob.reward) << k;
    }
  }
  // A snapshot of one rate estimate does not load into an environment of another.
  EnvOptions o;
  o.encoders = rig_encoders();
  o.encoders.rates = RateEstimate::kObserver;
  BinaryWriter w;
  make(o, 2).save(w);
  o.encoders.rates = RateEstimate::kCompensated;
  BatchEnv c = make(o, 2);
  BinaryReader r(w.bytes());
  const Status st = c.load(r);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("snapshot of rate estimate 2 does not fit compensated"), std::string::npos) << st.message();
}

// The model-based rate estimates (EnvOptions::encoders.rates) on episodes driven by a swinging
// action, the plant's parameters +-10 % off the estimates' model: the rates of the measured
// state against the true ones, after each episode's first 50 ms. The plain difference lags; the
// compensated difference removes the lag, the observer also filters the quantisation.
TEST(BatchEnv, ModelBasedRatesTrackTheTrueRatesCloserThanTheDifference) {
  double rms[3] = {};
  for (RateEstimate rates : {RateEstimate::kDifference, RateEstimate::kCompensated, RateEstimate::kObserver}) {
    EnvOptions o;
    o.seed = 11;
    o.encoders = rig_encoders();
    o.encoders.rates = rates;
    o.param_spread = 0.1;
    o.substeps = 1;  // sampled every 1 ms
    BatchEnv env = make(o, 8);
    StepOutput out;
    std::vector<float> act(8);
    double se = 0;
    long n = 0;
    for (int k = 0; k < 2000; ++k) {
      for (int i = 0; i < 8; ++i) act[i] = std::sin(0.004f * k * (1 + 0.3f * i) + i) > 0 ? 0.8f : -0.8f;
      env.step(act.data(), out);
      if (k < 50) continue;
      for (int i = 0; i < 8; ++i) {
        const State x = env.state(i), m = env.measured(i);
        se += (m.dalpha - x.dalpha) * (m.dalpha - x.dalpha) + (m.dbeta - x.dbeta) * (m.dbeta - x.dbeta);
        n += 2;
      }
    }
    rms[static_cast<int>(rates)] = std::sqrt(se / n);
  }
  EXPECT_LT(rms[1], 0.5 * rms[0]) << "compensated " << rms[1] << ", difference " << rms[0];
  EXPECT_LT(rms[2], 0.5 * rms[0]) << "observer " << rms[2] << ", difference " << rms[0];
  std::printf("rates' RMS error: difference %.4f, compensated %.4f, observer %.4f rad/s\n", rms[0], rms[1], rms[2]);
}

// The environment predicts its instances' model-based estimates all at once (the SIMD kernel);
// they are the bridge's scalar estimates (StateObserver, CompensatedDifference fed the same
// encoder angles and u) to rounding, on a swing, with and without the parameters spread.
TEST(BatchEnv, ModelBasedRatesAreTheBridgesScalarEstimates) {
  for (RateEstimate rates : {RateEstimate::kCompensated, RateEstimate::kObserver}) {
    for (double spread : {0.0, 0.1}) {
      SCOPED_TRACE(std::string(rate_estimate_name(rates)) + " spread " + std::to_string(spread));
      EnvOptions o;
      o.seed = 3;
      o.encoders = rig_encoders();
      o.encoders.rates = rates;
      o.param_spread = spread;
      o.substeps = 1;  // one sample per step
      constexpr int kN = 5;
      BatchEnv env = make(o, kN);
      const model::Coefficients h = model::coefficients(o.params);
      std::vector<estimation::StateObserver> obs(kN, estimation::StateObserver(h, estimation::ObserverConfig{}));
      std::vector<estimation::CompensatedDifference> comp(kN, estimation::CompensatedDifference(h, o.encoders.rate_window));
      for (int i = 0; i < kN; ++i) {
        env.reset_to(i, State{0.1 * i, -3.0 + 0.2 * i, 0.4, 0.0, 1.0, -1.0}, Equilibrium::kUpUp);
        obs[i].reset(env.measured(i));
        comp[i].reset(env.measured(i));
      }
      StepOutput out;
      std::vector<float> act(kN);
      double worst = 0, largest = 0;
      for (int k = 0; k < 600; ++k) {
        for (int i = 0; i < kN; ++i) act[i] = std::sin(0.01f * k * (1 + 0.2f * i)) > 0 ? 0.7f : -0.7f;
        env.step(act.data(), out);
        for (int i = 0; i < kN; ++i) {
          ASSERT_EQ(env.episode_step(i), k + 1) << "instance " << i << " ended its episode";
          const State m = env.measured(i);
          const double u = act[i] * o.u_max;
          const State e = rates == RateEstimate::kObserver ? obs[i].update(o.dt, u, m.theta, m.alpha, m.beta)
                                                           : comp[i].update(o.dt, u, m.theta, m.alpha, m.beta);
          for (double d : {m.dtheta - e.dtheta, m.dalpha - e.dalpha, m.dbeta - e.dbeta}) worst = std::max(worst, std::abs(d));
          largest = std::max({largest, std::abs(e.dalpha), std::abs(e.dbeta)});
        }
      }
      EXPECT_GT(largest, 5.0);  // a swing
      EXPECT_LT(worst, 1e-11);
    }
  }
}

TEST(BatchEnv, InvalidDeployedPathOptionsAreNamed) {
  EnvOptions o;
  o.encoders.counts_alpha = -1;
  o.encoders.rate_window = 64;
  o.latency_steps = 10;
  o.param_spread = 1.0;
  o.encoders.rates = RateEstimate::kObserver;
  o.encoders.observer.bandwidth = -5;
  auto env = BatchEnv::create(o, 1);
  ASSERT_FALSE(env.ok());
  for (const char* s : {"encoders.counts_alpha must be >= 0", "encoders.rate_window must be in [1, 63]",
                        "encoders.observer_bandwidth must be in (0, 2000] rad/s, got -5",
                        "latency_steps must be in [0, substeps - 1 = 9], got 10", "param_spread must be in [0, 1)"})
    EXPECT_NE(env.message().find(s), std::string::npos) << env.message();
  o = EnvOptions{};
  o.encoders.rates = RateEstimate::kCompensated;  // without encoder counts
  EXPECT_NE(o.validate().at(0).find("encoders.rates = compensated needs encoder counts"), std::string::npos);
  o = EnvOptions{};
  o.latency_steps = -1;
  EXPECT_NE(o.validate().at(0).find("latency_steps"), std::string::npos);
  o = EnvOptions{};
  o.param_spread = -0.1;
  EXPECT_NE(o.validate().at(0).find("param_spread"), std::string::npos);
}

}  // namespace
}  // namespace rdip::env
