// Recordings of the virtual rig made in-process, as `rdip record` makes them through a bridge run
// with `--rate-estimator difference` (same plant, encoders, noise and count-to-angle conversion;
// no DDS, no real time): the data of the identification tests.
#pragma once

#include <cmath>
#include <cstdint>
#include <stdexcept>

#include "core/constants.h"
#include "rig_protocol/encoders.h"
#include "rig_sim.h"
#include "sysid/excitation.h"
#include "sysid/recording.h"

namespace rdip::test {

inline sysid::Recording virtual_recording(const virtual_rig::RigOptions& rig, const sysid::Excitation& e) {
  virtual_rig::RigSim sim(rig);
  sysid::Recording r{"virtual", sysid::to_string(e), "in-process virtual rig", {}};
  rdip::rig::RateEstimator rt(10), ra(10), rb(10);
  const auto n = static_cast<std::int64_t>(std::llround(sysid::excitation_duration(e) / rig.dt));
  for (std::int64_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * rig.dt;
    rdip::rig::CommandPacket c;
    c.seq = static_cast<std::uint32_t>(k + 1);
    c.flags = rdip::rig::kCommandEnableMotor;
    c.value = static_cast<float>(sysid::excitation_u(e, t));
    sim.receive(c);
    const std::int64_t stamp = (k + 1) * static_cast<std::int64_t>(std::llround(rig.dt * 1e9));
    const auto tel = sim.step(stamp);
    sysid::Sample s;
    s.t = t;
    s.seq = static_cast<std::uint64_t>(k);
    s.theta = rdip::rig::counts_to_angle(tel.counts_theta, rig.encoders.counts_theta);
    s.alpha = -kPi + rdip::rig::counts_to_angle(tel.counts_alpha, rig.encoders.counts_alpha);
    s.beta = rdip::rig::counts_to_angle(tel.counts_beta, rig.encoders.counts_beta);
    s.dtheta = rt.add(stamp, s.theta), s.dalpha = ra.add(stamp, s.alpha), s.dbeta = rb.add(stamp, s.beta);
    s.u_cmd = c.value;
    s.u = tel.applied;
    r.samples.push_back(s);
  }
  return r;
}

// The identification tests' recording: `plant` behind the paper's encoders with round(0.5 N(0,1))
// counts of noise, driven by the excitation `spec` (which must parse).
inline sysid::Recording virtual_recording(const model::Params& plant, const char* spec, std::uint64_t seed) {
  virtual_rig::RigOptions o;
  o.params = plant;
  o.count_noise = 0.5;
  o.seed = seed;
  auto e = sysid::parse_excitation(spec);
  if (!e) throw std::invalid_argument(e.message());
  return virtual_recording(o, *e);
}

}  // namespace rdip::test
