#include "recipe/candidate.h"

#include <algorithm>
#include <cstdio>


namespace rdip::recipe {

namespace {

double below(double value, double bar) { return std::max(0.0, bar - value); }

}  // namespace

eval::EvalOptions evaluation_options(const model::Params& plant, const Bar& bar, bool deployed, std::uint64_t seed) {
  eval::EvalOptions o;
  o.env.params = plant;
  o.trials = bar.trials;
  o.reward_episodes = bar.reward_episodes;
  o.seed = seed;
  o.lqr_catch = deployed;
  o.catch_options.lqr_model = plant;
  return o;
}

double Score::shortfall(const Bar& bar) const {
  return below(deployed_cell, bar.deployed_cell) + below(alone_cell, bar.alone_cell) +
         below(alone_reward, bar.alone_reward) / 100.0 + below(spread_cell, bar.spread_cell);
}

double Score::teacher_shortfall(double cell, double reward) const {
  return below(deployed_cell, cell) + below(deployed_reward, reward) / 100.0;
}

std::string Score::line() const {
  char buf[160];
  std::snprintf(buf, sizeof buf, "alone %.2f / %.1f, deployed %.2f / %.1f, spread %.2f", alone_cell, alone_reward,
                deployed_cell, deployed_reward, spread_cell);
  return buf;
}

bool better(const Score& a, const Score& b, const Bar& bar) {
  const double sa = a.shortfall(bar), sb = b.shortfall(bar);
  if (sa != sb) return sa < sb;
  return a.alone_reward > b.alone_reward;
}

Result<Score> score(policy::Policy& policy, const model::Params& plant, const Bar& bar, std::uint64_t seed) {
  Score s;
  auto alone = eval::evaluate(policy, evaluation_options(plant, bar, false, seed));
  if (!alone) return Error{"the policy alone: " + alone.message()};
  s.alone_cell = alone->worst_cell_rate();
  s.alone_reward = alone->mean_reward;
  const eval::EvalOptions deployed_options = evaluation_options(plant, bar, true, seed);
  auto deployed = eval::evaluate(policy, deployed_options);
  if (!deployed) return Error{"the deployed controller: " + deployed.message()};
  s.deployed_cell = deployed->worst_cell_rate();
  s.deployed_reward = deployed->mean_reward;
  eval::Condition spread{"spread", "parameters", {}, 0, bar.spread};
  auto robust = eval::evaluate_robustness(policy, deployed_options, {spread});
  if (!robust) return Error{"the deployed controller under parameter spread: " + robust.message()};
  s.spread_cell = robust->front().report.worst_cell_rate();
  return s;
}

}  // namespace rdip::recipe
