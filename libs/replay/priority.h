// Options of proportional prioritized replay (Schaul et al. 2016, "Prioritized Experience
// Replay", §3.3 and §3.4), shared by `rdip train --local` and the replay buffer service:
//   P(i) = p_i^alpha / sum_k p_k^alpha,   p_i = |delta_i| + eps (the latest TD error of i),
//   w_i = (N P(i))^-beta / max_j w_j      (j over every stored transition, N of them),
// a new transition gets the largest priority seen so far (1 before any update), and beta goes
// linearly from beta0 at update 0 to 1 at update beta_updates.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace rdip::replay {

struct PriorityOptions {
  bool enabled = false;                   // false: uniform sampling
  double alpha = 0.6;                     // 0: uniform
  double beta0 = 0.4;
  std::int64_t beta_updates = 1'000'000;  // updates over which beta reaches 1
  double eps = 1e-6;

  // beta after `updates` learner updates.
  double beta(std::int64_t updates) const;
  // Every problem in words, naming the option as the command lines do (per_alpha for
  // --per-alpha ...); empty when valid.
  std::vector<std::string> validate() const;
};

}  // namespace rdip::replay
