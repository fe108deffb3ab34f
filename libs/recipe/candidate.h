// A candidate policy measured against the bar (recipe/options.h), on the plant's parameters:
// the policy alone and the deployed controller (the LQR catch designed on the plant's
// parameters, as the controller service given --params designs it), the 16 cells, the mean
// reward, and the deployed controller's cells with every parameter off by up to +-bar.spread.
// Every candidate of a run is measured on the same seed (common random numbers), one the
// final report does not use (held out: the report's figures are not the ones it was chosen by).
#pragma once

#include <cstdint>
#include <string>

#include "core/result.h"
#include "eval/evaluator.h"
#include "model/params.h"
#include "policy/policy.h"
#include "recipe/options.h"

namespace rdip::recipe {

struct Score {
  double alone_cell = 0, deployed_cell = 0, spread_cell = 0;  // worst of the 16 cells
  double alone_reward = 0, deployed_reward = 0;               // mean over bar.reward_episodes

  // How far below the bar, summed over its four parts (cells as rates, the reward in hundreds):
  // 0 when it is met.
  double shortfall(const Bar& bar) const;
  bool meets(const Bar& bar) const { return shortfall(bar) == 0; }
  // The teacher's part (the DAgger stage's teacher): the deployed controller's cells and reward.
  double teacher_shortfall(double cell, double reward) const;
  // One line for people: "alone 0.95 / 812.3, deployed 1.00 / 809.1, +-10 % 0.85".
  std::string line() const;
};

// The evaluation the bar is measured by: the plant's parameters, bar.trials per cell and
// bar.reward_episodes; deployed: the LQR catch designed on the plant's parameters (the
// controller is told the rig's identified model, as the controller service is by --params).
eval::EvalOptions evaluation_options(const model::Params& plant, const Bar& bar, bool deployed, std::uint64_t seed);

// a ranks above b by the bar: the smaller shortfall, then the higher reward alone.
bool better(const Score& a, const Score& b, const Bar& bar);

// The seed every candidate is measured on (the report uses rdip evaluate's default, 0).
constexpr std::uint64_t kSelectionSeed = 28'000'001;

// Errors: a policy that does not fit the evaluation (its observation form), invalid options.
Result<Score> score(policy::Policy& policy, const model::Params& plant, const Bar& bar,
                    std::uint64_t seed = kSelectionSeed);

}  // namespace rdip::recipe
