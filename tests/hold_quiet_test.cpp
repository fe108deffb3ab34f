// Quiet holds (issue 26, item 3): the deployed catch (the LQR, 10 ms zero-order hold) holding an
// upright equilibrium through the virtual rig's plant (its velocity loop, 1 ms), its encoders
// (20000/8192/4096 counts) and the bridge's observer (estimation/observer.h), the command 1 ms
// late, as in the 60 s demo but in one process and on no clock. The bridge's defaults keep u's
// standard deviation at rest well below 1 rad/s^2; the observer fixed at 200 rad/s (its
// configuration before issue 26) chattered at 2.2 (EP1) and 4.3 (EP3), as the demo did.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "control/lqr.h"
#include "estimation/observer.h"
#include "rig_protocol/encoders.h"
#include "services/virtual_rig/rig_sim.h"

namespace rdip {
namespace {

struct Hold {
  double u_std = 0;       // over the last 3 s of 4 [rad/s^2]
  double rate_rms = 0;    // of u's change per 1 ms sample [rad/s^3]
  double max_error = 0;   // of the pendulums' angles from the target over those 3 s [rad]
};

Hold hold(model::Equilibrium target, const estimation::ObserverConfig& oc) {
  auto lqr = control::LqrController::create(model::Params{}, control::LqrOptions{});
  EXPECT_TRUE(lqr.ok());
  virtual_rig::RigOptions ro;
  ro.initial = model::equilibrium_state(target);
  ro.initial.alpha += 0.02;
  virtual_rig::RigSim rig(ro);
  estimation::StateObserver obs(model::coefficients(model::Params{}), oc);
  const rig::EncoderSpec es;
  const model::Target t = model::target_angles(target);
  std::vector<double> us;
  double u = 0;
  std::uint32_t seq = 0;
  Hold h;
  for (int k = 0; k < 4000; ++k) {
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
    if (k >= 1000) {
      const model::State& s = rig.state();
      h.max_error = std::max({h.max_error, std::abs(model::wrap_angle(s.alpha - t.alpha)),
                              std::abs(model::wrap_angle(s.beta - t.beta))});
    }
  }
  double mean = 0, ss = 0, dd = 0;
  const int a = 1000, b = 4000;
  for (int i = a; i < b; ++i) mean += us[i] / (b - a);
  for (int i = a; i < b; ++i) ss += (us[i] - mean) * (us[i] - mean);
  for (int i = a + 1; i < b; ++i) dd += (us[i] - us[i - 1]) * (us[i] - us[i - 1]);
  h.u_std = std::sqrt(ss / (b - a));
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

}  // namespace
}  // namespace rdip
