// Quiet holds (issue 26, item 3): the deployed catch (the LQR, 10 ms zero-order hold) holding an
// upright equilibrium through the virtual rig's plant (its velocity loop, 1 ms), its encoders
// (20000/8192/4096 counts) and the bridge's observer (estimation/observer.h), the command 1 ms
// late, as in the 60 s demo but in one process and on no clock. The bridge's defaults keep u's
// standard deviation at rest well below 1 rad/s^2; the observer fixed at 200 rad/s (its
// configuration before issue 26) chattered at 2.2 (EP1) and 4.3 (EP3), as the demo did.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <vector>

#include "control/lqr.h"
#include "core/rng.h"
#include "estimation/observer.h"
#include "rig_protocol/encoders.h"
#include "rig_sim.h"

namespace rdip {
namespace {

struct Hold {
  double u_std = 0;       // over the last 3 s of 4 [rad/s^2]
  double rate_rms = 0;    // of u's change per 1 ms sample [rad/s^3]
  double max_error = 0;   // of the pendulums' angles from the target over those 3 s [rad]
};

// The loop: the rig ro from its initial state for `steps` ms, the catch (the LQR on Table 2)
// holding `target`; each(k, plant state) after every 1 ms step. Returns u at every step.
std::vector<double> run_hold(model::Equilibrium target, const estimation::ObserverConfig& oc,
                             const virtual_rig::RigOptions& ro, int steps,
                             const std::function<void(int, const model::State&)>& each) {
  auto lqr = control::LqrController::create(model::Params{}, control::LqrOptions{});
  EXPECT_TRUE(lqr.ok());
  virtual_rig::RigSim rig(ro);
  estimation::StateObserver obs(model::coefficients(model::Params{}), oc);
  const rig::EncoderSpec es;
  std::vector<double> us;
  double u = 0;
  std::uint32_t seq = 0;
  for (int k = 0; k < steps; ++k) {
    rig::CommandPacket c;
    c.seq = ++seq, c.mode = rig::CommandMode::kAcceleration, c.flags = rig::kCommandEnableMotor;
    c.value = static_cast<float>(u);
    rig.receive(c);
    const rig::TelemetryPacket tel = rig.step((k + 1) * 1'000'000LL);
    // The bridge: the angles as counts (alpha -pi at zero counts), the observer's rates.
    const double th = rig::counts_to_angle(tel.counts_theta, es.counts_theta);
    const double al = rig::counts_to_angle(tel.counts_alpha, es.counts_alpha) - kPi;
    const double be = rig::counts_to_angle(tel.counts_beta, es.counts_beta);
    model::State x{th, al, be, 0, 0, 0};
    if (k == 0)
      obs.reset(x);
    else
      x = obs.update(1e-3, u, th, al, be);
    // The controller, every 10 ms: the encoders' angles and the observer's rates.
    if ((k + 1) % 10 == 0) u = lqr->control({th, al, be, x.dtheta, x.dalpha, x.dbeta}, target);
    us.push_back(u);
    each(k, rig.state());
  }
  return us;
}

// u's standard deviation over samples [a, b).
double u_std(const std::vector<double>& us, int a, int b) {
  double mean = 0, ss = 0;
  for (int i = a; i < b; ++i) mean += us[i] / (b - a);
  for (int i = a; i < b; ++i) ss += (us[i] - mean) * (us[i] - mean);
  return std::sqrt(ss / (b - a));
}

Hold hold(model::Equilibrium target, const estimation::ObserverConfig& oc) {
  virtual_rig::RigOptions ro;
  ro.initial = model::equilibrium_state(target);
  ro.initial.alpha += 0.02;
  const model::Target t = model::target_angles(target);
  Hold h;
  const std::vector<double> us = run_hold(target, oc, ro, 4000, [&](int k, const model::State& s) {
    if (k >= 1000)
      h.max_error = std::max({h.max_error, std::abs(model::wrap_angle(s.alpha - t.alpha)),
                              std::abs(model::wrap_angle(s.beta - t.beta))});
  });
  const int a = 1000, b = 4000;
  double dd = 0;
  for (int i = a + 1; i < b; ++i) dd += (us[i] - us[i - 1]) * (us[i] - us[i - 1]);
  h.u_std = u_std(us, a, b);
  h.rate_rms = std::sqrt(dd / (b - a - 1)) / 1e-3;
  return h;
}

estimation::ObserverConfig fixed_200() {
  estimation::ObserverConfig c;
  c.rest_bandwidth = 0, c.dead_zone = 0;
  return c;
}

// Measured (2026-12-24): EP1 u std 0.28 rad/s^2 (fixed 200 rad/s: 2.36), EP3 0.66 (4.13).
TEST(QuietHold, TheBridgesObserverKeepsTheCatchQuietAtEP1AndEP3) {
  for (auto ep : {model::Equilibrium::kDownUp, model::Equilibrium::kUpUp}) {
    const Hold quiet = hold(ep, estimation::ObserverConfig{}), before = hold(ep, fixed_200());
    const int i = static_cast<int>(ep);
    EXPECT_LT(quiet.u_std, 0.8) << "EP" << i;
    EXPECT_GT(before.u_std, 2.0) << "EP" << i << ": the chatter this test is about";
    EXPECT_LT(quiet.rate_rms, 0.25 * before.rate_rms) << "EP" << i;
    // Held as closely as before (within a few encoder counts).
    EXPECT_LT(quiet.max_error, 0.01) << "EP" << i;
    EXPECT_LT(quiet.max_error, 2 * before.max_error + 0.002) << "EP" << i;
    std::printf("EP%d: u std %.3f (fixed 200 rad/s: %.3f) rad/s^2, rate rms %.0f (%.0f) rad/s^3, max error %.4f (%.4f) rad\n",
                i, quiet.u_std, before.u_std, quiet.rate_rms, before.rate_rms, quiet.max_error, before.max_error);
  }
}


// The quiet observer on plants that are not the model (the catch and the observer designed on
// Table 2, every parameter but g and the damping off by up to +-10 %, the command 2 ms late), as
// the evaluation's "combined" condition runs it: each plant held from a start near the
// equilibrium (angles within 0.05 rad, rates within 0.5 rad/s) for 6 s; held when over the last
// 2 s the pendulums stay within 0.1 rad and the arm slower than 1 rad/s (the evaluation's
// tolerances). Measured (2026-12-24), held of 150 plants, EP1 / EP3: fixed 200 rad/s 1.00 / 0.90;
// the defaults (the arm at rest below 0.4 rad/s) 0.98 / 0.91 (at 0.2: 1.00 / 0.91); without the
// arm's rest test 0.97 / 0.78 (the slow observer let the catch's slow arm mode swing).
struct OffModel {
  double held = 0;   // the share of plants held
  double u_std = 0;  // u's standard deviation over the last 3 s, mean over the held plants [rad/s^2]
};

OffModel hold_off_model(model::Equilibrium target, const estimation::ObserverConfig& oc, int plants) {
  const model::Target t = model::target_angles(target);
  Rng rng(77);
  OffModel r;
  int held = 0;
  for (int n = 0; n < plants;) {
    virtual_rig::RigOptions ro;
    for (const auto& f : model::param_fields())
      if (f.kind != model::FieldKind::kGravity && f.kind != model::FieldKind::kDamping)
        ro.params.*f.member *= rng.uniform(0.9, 1.1);
    if (!model::validate(ro.params).empty()) continue;
    ++n;
    ro.latency_cycles = 2;
    ro.initial = model::equilibrium_state(target);
    ro.initial.alpha += rng.uniform(-0.05, 0.05), ro.initial.beta += rng.uniform(-0.05, 0.05);
    ro.initial.dalpha += rng.uniform(-0.5, 0.5), ro.initial.dbeta += rng.uniform(-0.5, 0.5);
    bool ok = true;
    const std::vector<double> us = run_hold(target, oc, ro, 6000, [&](int k, const model::State& s) {
      if (k >= 4000 && (std::abs(model::wrap_angle(s.alpha - t.alpha)) > 0.1 ||
                        std::abs(model::wrap_angle(s.beta - t.beta)) > 0.1 || std::abs(s.dtheta) > 1.0))
        ok = false;
    });
    if (!ok) continue;
    ++held;
    r.u_std += u_std(us, 3000, 6000);
  }
  r.held = static_cast<double>(held) / plants;
  if (held) r.u_std /= held;
  return r;
}

TEST(QuietHold, OnPlantsOffTheModelTheQuietObserverHoldsAsOftenAsTheFixedOne) {
  estimation::ObserverConfig no_arm_test;
  no_arm_test.rest_arm_speed = 0;
  for (auto ep : {model::Equilibrium::kDownUp, model::Equilibrium::kUpUp}) {
    const int i = static_cast<int>(ep);
    const OffModel quiet = hold_off_model(ep, estimation::ObserverConfig{}, 150);
    const OffModel fixed = hold_off_model(ep, fixed_200(), 150);
    const OffModel without = hold_off_model(ep, no_arm_test, 150);
    std::printf("EP%d of 150 plants +-10 %%: held %.2f (fixed 200 rad/s %.2f, without the arm's rest test %.2f), "
                "u std %.2f (%.2f, %.2f) rad/s^2\n", i, quiet.held, fixed.held, without.held, quiet.u_std, fixed.u_std,
                without.u_std);
    EXPECT_GE(quiet.held, fixed.held - 0.02) << "EP" << i;
    EXPECT_LT(quiet.u_std, 0.5 * fixed.u_std) << "EP" << i;
    if (ep == model::Equilibrium::kUpUp)
      EXPECT_LT(without.held, quiet.held - 0.05) << "the arm's rest test is what keeps EP3 held";
  }
}

}  // namespace
}  // namespace rdip
