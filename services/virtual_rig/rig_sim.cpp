#include "core/constants.h"
#include "rig_sim.h"

#include <algorithm>
#include <cmath>

namespace rdip::virtual_rig {

namespace {
}

std::vector<std::string> RigOptions::validate() const {
  std::vector<std::string> p = model::validate(params);
  if (!(dt > 0 && dt <= 0.01)) p.push_back("dt must be in (0, 0.01] s");
  if (!(velocity_gain >= 0)) p.push_back("velocity_gain must be >= 0");
  if (!(motor_accel_max > 0)) p.push_back("motor_accel_max must be > 0");
  if (!(coast_time > 0)) p.push_back("coast_time must be > 0");
  if (latency_cycles < 0 || latency_cycles > RigSim::kMaxLatency)
    p.push_back("latency must be 0.." + std::to_string(RigSim::kMaxLatency) + " cycles");
  if (!(count_noise >= 0 && count_noise <= 100)) p.push_back("count_noise must be in [0, 100]");
  if (!(trip_speed >= 0)) p.push_back("trip_speed must be >= 0");
  if (command_timeout_cycles < 1) p.push_back("command_timeout must be >= 1 cycle");
  for (int c : {encoders.counts_theta, encoders.counts_alpha, encoders.counts_beta})
    if (c < 4 || c > 1'000'000) p.push_back("encoder counts per revolution must be 4..1000000");
  return p;
}

RigSim::RigSim(const RigOptions& o)
    : o_(o), h_(model::coefficients(o.params)), rng_(o.seed), x_(o.initial) {}

void RigSim::set_state(const model::State& x, int hold_cycles) {
  x_ = held_ = x;
  omega_ref_ = x.dtheta;
  hold_left_ = hold_cycles;
}

void RigSim::receive(const rig::CommandPacket& c) {
  const std::size_t slot = cycle_ % pipe_.size();
  pipe_[slot] = c;  // the newest of this cycle wins
  pipe_valid_[slot] = true;
}

rig::TelemetryPacket RigSim::step(std::int64_t stamp_ns) {
  // The command that arrived latency_cycles ago becomes active now.
  const std::size_t due = (cycle_ + pipe_.size() - static_cast<std::size_t>(o_.latency_cycles)) % pipe_.size();
  if (cycle_ >= static_cast<std::uint64_t>(o_.latency_cycles) && pipe_valid_[due]) {
    active_ = pipe_[due];
    have_active_ = true;
    pipe_valid_[due] = false;
    since_command_ = 0;
  } else {
    ++since_command_;
  }
  const bool timed_out = since_command_ > o_.command_timeout_cycles;
  const bool enable = have_active_ && !timed_out && (active_.flags & rig::kCommandEnableMotor);
  // A trip latches until the host sends a command with the motor disabled.
  if (have_active_ && !(active_.flags & rig::kCommandEnableMotor)) tripped_ = false;

  double acc;
  if (enable && !tripped_) {
    const double v = active_.value;
    double ff = 0.0;
    if (active_.mode == rig::CommandMode::kAcceleration) {
      omega_ref_ += v * o_.dt;
      ff = v;
    } else {
      omega_ref_ = v;
    }
    acc = std::clamp(ff + o_.velocity_gain * (omega_ref_ - x_.dtheta), -o_.motor_accel_max,
                     o_.motor_accel_max);
  } else {
    acc = -x_.dtheta / o_.coast_time;
    omega_ref_ = x_.dtheta;
  }
  if (hold_left_ > 0) {
    --hold_left_;
    x_ = held_;
    omega_ref_ = x_.dtheta;
    acc = 0.0;
  } else {
    x_ = model::rk4_step(h_, x_, acc, o_.dt);
  }
  if (o_.trip_speed > 0 && std::abs(x_.dtheta) > o_.trip_speed) tripped_ = true;
  ++cycle_;

  auto counts = [&](double angle, int cpr) {
    double c = std::floor(angle * cpr / (2 * kPi));
    if (o_.count_noise > 0) c += std::round(o_.count_noise * rng_.normal());
    return static_cast<std::int32_t>(c);
  };
  rig::TelemetryPacket t;
  t.seq = ++seq_;
  t.stamp_ns = stamp_ns;
  // Counts are zero at power-up with the pendulums hanging at rest: theta = 0, alpha = -pi, beta = 0.
  t.counts_theta = counts(x_.theta, o_.encoders.counts_theta);
  t.counts_alpha = counts(x_.alpha + kPi, o_.encoders.counts_alpha);
  t.counts_beta = counts(x_.beta, o_.encoders.counts_beta);
  t.command_seq = have_active_ ? active_.seq : 0;
  t.status = rig::kStatusVirtual;
  if (enable && !tripped_) t.status |= rig::kStatusMotorEnabled;
  if (tripped_) t.status |= rig::kStatusSpeedTrip;
  if (timed_out) t.status |= rig::kStatusCommandTimeout;
  t.applied = static_cast<float>(acc);
  return t;
}

}  // namespace rdip::virtual_rig
