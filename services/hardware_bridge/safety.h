// The bridge's safety governor: the lifecycle state machine and every limit between a Command
// and the motor, as a pure step function so it can be tested without a rig. The motor is driven
// only while ACTIVE, or while bringing the arm to rest (STOPPING, FAULT, ESTOP) under the bounded
// deceleration stop_decel. Single-threaded, no allocation.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace rdip::bridge {

enum class Lifecycle { kInactive = 0, kActive = 1, kStopping = 2, kFault = 3, kEStop = 4 };
enum class Transition { kActivate = 0, kDeactivate = 1, kReset = 2 };
const char* to_string(Lifecycle s);

struct SafetyConfig {
  double u_max = 50.0;          // |u| clamp [rad/s^2] (the paper's input range)
  double max_arm_speed = 25.0;  // trip: |theta'| above this stops control (paper §4.2) [rad/s]
  double stop_decel = 20.0;     // bounded deceleration of every ramp to rest [rad/s^2]
  double rest_speed = 0.05;     // |theta'| below this counts as at rest [rad/s]
  double stale_timeout = 0.05;  // no Command for this long: ramp to rest [s]
  double link_timeout = 0.05;   // no valid telemetry for this long: FAULT [s]

  std::vector<std::string> validate() const;
};

// State flags, as in idl/rt.idl STATE_FLAG_*.
inline constexpr std::uint32_t kFlagMotorEnabled = 1, kFlagCommandStale = 2, kFlagSpeedTrip = 4,
                               kFlagEStop = 8, kFlagLinkLost = 16, kFlagAccelLimited = 32;

struct SafetyInputs {
  double dtheta = 0.0;              // measured arm speed [rad/s]
  std::optional<double> command;    // the newest Command's u, if any was ever received
  double command_age = 1e9;         // seconds since it arrived
  double telemetry_age = 0.0;       // seconds since the last valid telemetry
  bool rig_fault = false;           // the rig reports its own trip or fault
  bool estop = false;               // E-stop engaged (latched topic)
  std::optional<Transition> request;
};

struct SafetyOutput {
  double u = 0.0;       // arm acceleration to command [rad/s^2]
  bool enable = false;  // motor enabled
  Lifecycle state = Lifecycle::kInactive;
  std::uint32_t flags = 0;
};

struct SafetyCounters {
  // speed_trips counts every trip out of ACTIVE, by the arm speed or by the rig's own fault flag;
  // rig_faults those of them where the rig reported the fault (the rest: the measured speed).
  std::uint64_t stale_events = 0, speed_trips = 0, accel_clamps = 0, estops = 0, link_losses = 0,
                rig_faults = 0;
  double last_trip_dtheta = 0.0;  // the measured arm speed at the latest trip [rad/s]
};

class SafetyGovernor {
 public:
  SafetyGovernor(const SafetyConfig& c, double dt) : c_(c), dt_(dt) {}
  SafetyOutput step(const SafetyInputs& in);
  Lifecycle state() const { return state_; }
  const SafetyCounters& counters() const { return n_; }

 private:
  double ramp(double dtheta) const;  // -sign(w) min(stop_decel, |w| / dt)
  SafetyConfig c_;
  double dt_;
  Lifecycle state_ = Lifecycle::kInactive;
  bool stale_ = false;
  bool tripped_ = false;
  SafetyCounters n_;
};

}  // namespace rdip::bridge
