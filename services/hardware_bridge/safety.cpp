#include "safety.h"

#include <algorithm>
#include <cmath>

namespace rdip::bridge {

const char* to_string(Lifecycle s) {
  switch (s) {
    case Lifecycle::kInactive: return "INACTIVE";
    case Lifecycle::kActive: return "ACTIVE";
    case Lifecycle::kStopping: return "STOPPING";
    case Lifecycle::kFault: return "FAULT";
    case Lifecycle::kEStop: return "ESTOP";
  }
  return "?";
}

std::vector<std::string> SafetyConfig::validate() const {
  std::vector<std::string> p;
  if (!(u_max > 0 && u_max <= 1000)) p.push_back("u_max must be in (0, 1000] rad/s^2");
  if (!(max_arm_speed > 0)) p.push_back("max_arm_speed must be > 0 rad/s");
  if (!(stop_decel > 0 && stop_decel <= u_max)) p.push_back("stop_decel must be in (0, u_max] rad/s^2");
  if (!(rest_speed > 0)) p.push_back("rest_speed must be > 0 rad/s");
  if (!(stale_timeout > 0)) p.push_back("stale_timeout must be > 0 s");
  if (!(link_timeout > 0)) p.push_back("link_timeout must be > 0 s");
  return p;
}

double SafetyGovernor::ramp(double w) const {
  const double a = std::min(c_.stop_decel, std::abs(w) / dt_);
  return w > 0 ? -a : w < 0 ? a : 0.0;
}

SafetyOutput SafetyGovernor::step(const SafetyInputs& in) {
  const bool link_lost = in.telemetry_age > c_.link_timeout;
  const bool at_rest = std::abs(in.dtheta) < c_.rest_speed;

  // Transitions that any state may take.
  if (in.estop && state_ != Lifecycle::kEStop) {
    state_ = Lifecycle::kEStop;
    ++n_.estops;
  }
  if (state_ == Lifecycle::kActive) {
    if (std::abs(in.dtheta) > c_.max_arm_speed || in.rig_fault) {
      state_ = Lifecycle::kFault;
      tripped_ = true;
      ++n_.speed_trips;
      if (in.rig_fault) ++n_.rig_faults;
      n_.last_trip_dtheta = in.dtheta;
    } else if (link_lost) {
      state_ = Lifecycle::kFault;
      ++n_.link_losses;
    } else if (in.request == Transition::kDeactivate) {
      state_ = Lifecycle::kStopping;
    }
  }
  switch (state_) {
    case Lifecycle::kInactive:
      if (in.request == Transition::kActivate && !link_lost) state_ = Lifecycle::kActive;
      break;
    case Lifecycle::kFault:
      if (in.request == Transition::kReset && at_rest) {
        state_ = Lifecycle::kInactive;
        tripped_ = false;
      }
      break;
    case Lifecycle::kEStop:
      if (!in.estop && at_rest) state_ = Lifecycle::kInactive;
      break;
    default: break;
  }

  SafetyOutput out;
  out.state = state_;
  if (state_ == Lifecycle::kActive) {
    const bool stale = !in.command || in.command_age > c_.stale_timeout;
    if (stale && !stale_) ++n_.stale_events;
    stale_ = stale;
    if (stale) {
      out.u = ramp(in.dtheta);
      out.flags |= kFlagCommandStale;
    } else {
      out.u = std::clamp(*in.command, -c_.u_max, c_.u_max);
      if (out.u != *in.command) {
        ++n_.accel_clamps;
        out.flags |= kFlagAccelLimited;
      }
    }
    out.enable = true;
  } else if (state_ == Lifecycle::kInactive) {
    stale_ = false;
  } else {
    // STOPPING, FAULT, ESTOP: bring the arm to rest under the bounded deceleration, then let go.
    stale_ = false;
    if (!at_rest && !link_lost) {
      out.u = ramp(in.dtheta);
      out.enable = true;
    } else if (state_ == Lifecycle::kStopping) {
      state_ = out.state = Lifecycle::kInactive;
    }
  }
  if (out.enable) out.flags |= kFlagMotorEnabled;
  if (tripped_) out.flags |= kFlagSpeedTrip;
  if (state_ == Lifecycle::kEStop) out.flags |= kFlagEStop;
  if (link_lost) out.flags |= kFlagLinkLost;
  return out;
}

}  // namespace rdip::bridge
