// The emulated rig behind the UDP protocol (docs/rig_protocol.md): the model (Eqs. 1-6, RK4) at
// 1 ms, the arm driven through a velocity loop that tracks the integrated acceleration command,
// encoders quantised at the paper's resolutions, configurable command latency, count noise and
// parameter error (a Params different from the controller's), disturbances, the rig's own speed
// protection and command timeout. Single-threaded; step() does not allocate.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/rng.h"
#include "model/dynamics.h"
#include "rig_protocol/encoders.h"
#include "rig_protocol/packet.h"

namespace rdip::virtual_rig {

struct RigOptions {
  model::Params params;            // the "true" plant: set fields to emulate parameter error
  rig::EncoderSpec encoders;
  double dt = 1e-3;                // physics and telemetry period [s]
  double velocity_gain = 300.0;    // velocity loop: theta'' = u + kv (omega_ref - theta') [1/s]
  double motor_accel_max = 400.0;  // what the motor can deliver [rad/s^2]
  double coast_time = 0.2;         // motor off: the arm coasts to rest with this time constant [s]
  int latency_cycles = 0;          // commands take effect this many cycles after arrival
  double count_noise = 0.0;        // std-dev of added encoder noise [counts]
  double trip_speed = 30.0;        // the rig's own arm-speed protection [rad/s] (0: off)
  int command_timeout_cycles = 100;  // no command for this long: motor off
  std::uint64_t seed = 0;
  model::State initial = model::equilibrium_state(model::Equilibrium::kDownDown);

  std::vector<std::string> validate() const;
};

class RigSim {
 public:
  static constexpr int kMaxLatency = 256;
  explicit RigSim(const RigOptions& o);

  // A command that arrived this cycle (decoded and sequence-checked by the caller).
  void receive(const rig::CommandPacket& c);
  // Advances one period and returns the telemetry sampled at its end (stamp = rig time).
  rig::TelemetryPacket step(std::int64_t stamp_ns);

  void impulse(double dalpha, double dbeta) { x_.dalpha += dalpha, x_.dbeta += dbeta; }
  // Places the rig at x and holds it there (as a hand would) for hold_cycles, then lets go:
  // the bridge's rate estimate settles before the pendulum moves.
  void set_state(const model::State& x, int hold_cycles = 0);
  const model::State& state() const { return x_; }
  bool tripped() const { return tripped_; }

 private:
  RigOptions o_;
  model::Coefficients h_;
  Rng rng_;
  model::State x_;
  double omega_ref_ = 0.0;
  model::State held_{};
  int hold_left_ = 0;
  bool tripped_ = false;
  int since_command_ = 1 << 20;
  std::array<rig::CommandPacket, kMaxLatency + 1> pipe_{};  // commands by arrival cycle
  std::array<bool, kMaxLatency + 1> pipe_valid_{};
  std::uint64_t cycle_ = 0;
  rig::CommandPacket active_{};
  bool have_active_ = false;
  std::uint32_t seq_ = 0;
};

}  // namespace rdip::virtual_rig
