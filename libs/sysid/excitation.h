// Excitation signals for identification (paper §2.2): arm-acceleration programs u(t) that the
// recorder sends through the bridge. A pure function of (spec, t); specs read and write as one
// line ("free-swing amplitude=8 pulse=0.1 rest=4 repeats=3"), stored in the recording's header.
//   none        u = 0 (record what another controller does, or a hand-started swing)
//   sine        the 2 s sine of Fig. 3: u = amplitude sin(2 pi frequency t) for `duration` s,
//               then rest for `rest` s (the free response)
//   free-swing  the patterned arm motion: `repeats` doublets +A (T) -A (2T) +A (T) that leave the
//               arm where it started and at rest, pulse width T growing 1x, 2x, 3x ... so that both
//               pendulum modes are excited, each followed by `rest` s of free swing
// Every program starts with `lead` s of u = 0 (the bridge's rate estimate settles).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "core/result.h"

namespace rdip::sysid {

struct Excitation {
  enum class Kind { kNone, kSine, kFreeSwing };
  Kind kind = Kind::kFreeSwing;
  double amplitude = 8.0;   // [rad/s^2] (sine: 10) small swings: 40 sends the pendulums over the top
  double frequency = 1.0;   // [Hz] sine
  double duration = 2.0;    // [s] sine; for none: the whole program
  double pulse = 0.1;       // [s] free-swing: the first doublet's pulse width T
  double rest = 4.0;        // [s] free response after each doublet / after the sine
  int repeats = 3;          // free-swing doublets
  double lead = 1.0;        // [s] u = 0 before the program

  std::vector<std::string> validate() const;  // names the field and its allowed range
};

// Parses "KIND key=value ..." (keys as the fields above); unknown keys are errors.
Result<Excitation> parse_excitation(std::string_view spec);
std::string to_string(const Excitation& e);

// The commanded arm acceleration at t seconds after the start [rad/s^2]; 0 after the end.
double excitation_u(const Excitation& e, double t);
// Total length of the program [s].
double excitation_duration(const Excitation& e);
// The largest arm speed the program asks for [rad/s] (checked against the bridge's limit).
double excitation_peak_speed(const Excitation& e);
// Which rest of the program t falls in: the free-swing doublet's index, 0 for the sine's rest,
// -1 outside a rest (and for none).
int excitation_rest(const Excitation& e, double t);

// The recorder's command on the rig: excitation_u, except that at the start of each rest the
// arm is first brought to rest, u = -theta' / kBrakeTau (at most the amplitude), until
// |theta'| < kRestSpeed or half the rest has gone; then u = 0 to the rest's end. On the rig a
// doublet is applied as late as the command path delivers it (a recorder short of CPU, a
// lost Command), and 10 ms late on one edge leaves the arm moving at 0.08 rad/s at A = 8:
// the free swing that least squares needs (|theta'| < 0.1 rad/s) would be lost. With the
// commands on time the arm is at rest already and this is excitation_u exactly.
class ExcitationPlayer {
 public:
  static constexpr double kBrakeTau = 0.1;    // [s] the brake's time constant
  static constexpr double kRestSpeed = 0.05;  // [rad/s] where the brake lets go (half of least squares' bound)

  explicit ExcitationPlayer(const Excitation& e) : e_(e) {}
  // t: seconds from the program's start; dtheta: the arm's rate now [rad/s].
  double command(double t, double dtheta);
  const Excitation& excitation() const { return e_; }

 private:
  Excitation e_;
  int released_ = -1;  // the last rest whose brake let go
};

}  // namespace rdip::sysid
