// Scenario files (scenarios/*.yaml, format in scenarios/README.md): a timeline of target changes,
// disturbances and E-stops, and checks evaluated on the recorded run. Parsing refuses unknown
// keys and out-of-range values with a message naming the file and the field. Values only.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/result.h"
#include "model/dynamics.h"

namespace rdip::scenario {

struct Event {
  double at = 0.0;             // seconds from the start of the run
  std::optional<int> target;   // a new target EP 0..3
  std::optional<double> impulse_dalpha, impulse_dbeta;  // added to the pendulum rates [rad/s]
  std::optional<bool> estop;   // engage (true) or release (false)
};

struct Check {
  enum class Kind { kReach, kStay, kRecover, kQuiet };
  std::string name;
  Kind kind = Kind::kStay;
  int target = 0;
  double from = 0.0;       // reach: start of the window; stay: start; recover: the disturbance time
  double within = 0.0;     // reach/recover: the error must be inside the tolerance by from + within
  double duration = 0.0;   // stay: window length
  double hold = 0.5;       // reach/recover: and stay inside for this long
  double tolerance = 0.1;  // on max(|wrap(alpha - alpha*)|, |wrap(beta - beta*)|) [rad]
  // quiet (issue 26): over [from, from + duration] the input's standard deviation [rad/s^2] and,
  // when given, the rms of its rate of change between samples [rad/s^3]. No target.
  double max_std = 0.0;
  std::optional<double> max_rate_rms;
};

struct Scenario {
  std::string name;
  std::string description;
  double duration = 10.0;
  std::optional<model::State> initial_state;  // virtual rig only (held, then released)
  std::vector<Event> events;                   // sorted by time
  std::vector<Check> checks;
};

Result<Scenario> load_scenario(const std::string& path);
Result<Scenario> parse_scenario(const std::string& text, const std::string& source = "<string>");

// One recorded sample of the run.
struct Sample {
  double t;
  model::State x;
  double u;
  int lifecycle;
  unsigned flags;
};

struct CheckResult {
  std::string name;
  bool passed = false;
  std::string detail;  // what was seen: when the error entered the tolerance, the worst error
};

// The pendulums' distance from ep (the wrapped angle errors, the larger of the two).
double ep_error(const model::State& x, int ep);
CheckResult evaluate(const Check& c, const std::vector<Sample>& run);

}  // namespace rdip::scenario
