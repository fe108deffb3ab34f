// Open-loop simulation of Eq. (6) under a piecewise-constant input, with the paper's fixed-step
// RK4 or with SUNDIALS CVODE as the reference. Both go through simulate(), so the CVODE check
// (cvode_check.h) and `rdip sim` compare like with like.
#pragma once

#include <string>
#include <vector>

#include "core/result.h"
#include "model/dynamics.h"

namespace rdip::model {

enum class Integrator { kRk4, kCvode };

// The defaults are the reference's (issue 26): on the chaotic test trajectories of
// cvode_check_test.cpp (arm spinning at 3 rad/s, undamped, near EP3, 2 s) they keep CVODE within
// 3e-9 rad of a long-double solution, where RK4 at 1 ms is 5e-7 to 1e-5 away. At the old
// rtol 1e-10, atol 1e-12 it was up to 6e-6 away: looser than RK4. At full order (12) the error
// of Adams at these tolerances is erratic on a chaotic run (a looser tolerance is sometimes
// closer, up to 1e-8 at 1e-14); order 5 makes it regular (a step limit instead broke the
// Jacobi integral's conservation at 7 rad/s). The cost: docs/benchmarks.md.
struct CvodeOptions {
  enum class Method { kAdams, kBdf };
  Method method = Method::kAdams;  // Adams-Moulton: the non-stiff reference
  double rtol = 1e-14;
  double atol = 1e-16;
  int max_order = 5;           // Adams 1..12, BDF 1..5
  long max_steps = 1'000'000;  // internal steps per output interval before giving up
};
// The tightest rtol CVODE accepts in double (below it: CV_TOO_MUCH_ACC, uround * ||y|| > 1).
inline constexpr double kTightestRtol = 3e-16;

// u is held from t_start until the next segment's t_start (the last one to the end).
struct InputSegment {
  double t_start;
  double u;
};
using InputSignal = std::vector<InputSegment>;

struct SimOptions {
  Integrator integrator = Integrator::kRk4;
  double dt = 1e-3;      // RK4 step; input times must be multiples of it
  double sample = 1e-2;  // output period; a multiple of dt
  double duration = 1.0;
  CvodeOptions cvode;
};

struct Sample {
  double t;
  State x;
  double u;  // the input held at t
};

// Every problem with the options and the input, in words; empty when valid.
std::vector<std::string> validate(const SimOptions& options, const InputSignal& input);

// Rows at t = 0, sample, 2 sample, ... up to and including the duration. Errors: invalid options
// or input (see validate), a non-finite initial state, a CVODE failure (its message).
// A trajectory that goes non-finite under RK4 is returned as computed; callers check isfinite.
Result<std::vector<Sample>> simulate(const Coefficients& h, const State& x0,
                                     const InputSignal& input, const SimOptions& options);

// Number of whole steps of `step` in `span` when span is a multiple of step (within 1e-9 of a
// step), else -1.
long whole_steps(double span, double step);

}  // namespace rdip::model
