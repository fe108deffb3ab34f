// The success rule of a transition trial (issue 7): within the horizon the state settles within
// a tolerance of the target equilibrium and stays there for the last `hold_s` seconds.
// Angles are compared after wrapping to [-pi, pi); the arm's angle is free (any theta is an
// equilibrium of the pendulums), its speed must be small.
#pragma once

#include <vector>

#include "model/dynamics.h"

namespace rdip::eval {

struct Tolerance {
  double angle = 0.15;       // |wrap(alpha - alpha*)|, |wrap(beta - beta*)| [rad] (about 8.6 degrees)
  double rate = 1.0;         // |alpha'|, |beta'| [rad/s]
  double arm_speed = 1.0;    // |theta'| [rad/s]
};

bool within(const model::State& x, model::Equilibrium target, const Tolerance& tol);

// A trajectory sampled every `dt` seconds succeeds when every sample of its last hold_s seconds
// is within the tolerance. An empty or shorter trajectory fails.
bool settled(const std::vector<model::State>& trajectory, double dt, model::Equilibrium target,
             const Tolerance& tol, double hold_s);

}  // namespace rdip::eval
