// The real-time plane's samples as the rt tests send them, for rig "rig0".
#pragma once

#include "cyclone/rt_topics.h"

namespace rdip::test {

inline rdip_rt_LifecycleRequest lifecycle_request(unsigned long long seq, rdip_rt_LifecycleTransition t) {
  rdip_rt_LifecycleRequest r{};
  cyclone::set_string(r.rig, "rig0");
  r.seq = seq;
  r.transition = t;
  return r;
}

// A press (engaged) for "<prefix>/estop", or a release for "<prefix>/estop_release".
inline rdip_rt_EStop estop_sample(bool engaged) {
  rdip_rt_EStop e{};
  cyclone::set_string(e.rig, "rig0");
  e.engaged = engaged;
  return e;
}

inline rdip_rt_Command command_sample(unsigned long long seq, double u) {
  rdip_rt_Command c{};
  cyclone::set_string(c.rig, "rig0");
  c.seq = seq;
  c.u = u;
  return c;
}

}  // namespace rdip::test
