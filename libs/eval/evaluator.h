// The evaluation harness of issue 7: how well a policy does what users come for.
//  - the transition matrix: from rest at each equilibrium (small random perturbation) toward
//    each target, `trials` each: 12 transitions and 4 holds, success by eval/success.h;
//  - the mean episode reward over the paper's start distribution (Eq. 15) with random targets,
//    comparable to the paper's 897 of 1000;
//  - recovery: an impulse on alpha' and on beta' at each equilibrium, recovered within
//    recover_s and held for hold_s.
// The environment is the training one (libs/env) with the policy's observation encoding, rate
// scale and action scale, so the policy sees exactly what it saw in training; its deployed-path
// options (quantised encoders, latency, parameter spread) are the robustness part: the same
// matrix and recovery under each of a list of conditions (evaluate_robustness).
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "control/policy_controller.h"
#include "core/result.h"
#include "env/options.h"
#include "eval/success.h"
#include "mpc/mppi.h"
#include "policy/policy.h"

namespace rdip::eval {

struct EvalOptions {
  env::EnvOptions env;              // physics, limits, parameters, encoders, latency, spread;
                                    // observation encoding and scales taken from the policy
  int trials = 20;                  // per cell of the matrix and per recovery case
  double start_angle_noise = 0.05;  // [rad], uniform +- on alpha, beta (and theta) at the start
  double start_rate_noise = 0.05;   // [rad/s], uniform +- on the three rates
  Tolerance tolerance;
  double horizon_s = 10.0;  // a trial's length
  double hold_s = 2.0;      // it must stay within tolerance for the last hold_s
  int reward_episodes = 100;
  double impulse_dalpha = 4.0;  // [rad/s] added to alpha' in the alpha recovery case
  double impulse_dbeta = 6.0;   // [rad/s] added to beta' in the beta recovery case
  // Each recovery trial's impulse times U(1 - s, 1 + s) (0: every trial the stated impulse).
  // Recovery from a given size can depend on it in bands (a re-catch after a loop succeeds or
  // not by the size): a spread averages a range instead of one point of it.
  double impulse_spread = 0.0;
  double settle_s = 2.0;        // at the equilibrium before the impulse
  double recover_s = 3.0;       // back within tolerance by then, and held for hold_s after
  std::uint64_t seed = 0;
  // The deployed controller instead of the policy alone: the policy with the LQR catching near
  // the target (control::PolicyController's rule, the controller service's default), the LQR
  // designed on catch_options.lqr_model (Table 2 unless told the rig's) as the controller
  // service's is (not on env.params: the deployed controller does not know the plant's error),
  // at the agent period, and fed what the policy
  // is fed (the measured state when encoders are on).
  bool lqr_catch = false;
  control::PolicyControllerOptions catch_options;
  control::LqrOptions lqr;
  // Planning at run time (mpc/planned_controller.h): the controller above (the policy, or the
  // deployed one) refined at every agent step by a fresh MPPI plan with itself as the prior,
  // planned from the state it measures, on catch_options.lqr_model (as the catch's LQR, not on env.params: the
  // controller does not know the plant's error). Unset: no planning. The plans of
  // a step's instances are spread over plan_threads threads; the result does not depend on how
  // many (each plan's noise is seeded by the evaluation's seed, the instance and the step).
  std::optional<mpc::MppiOptions> plan;
  int plan_threads = 1;
  // Bounds before allocation (issue 27): the episodes of one measurement run as one batch of
  // environments (1e7 of them took > 4 GB and kept growing).
  static constexpr int kMaxTrials = 100000;
  static constexpr int kMaxRewardEpisodes = 100000;
  static constexpr int kMaxPlanThreads = 256;

  std::vector<std::string> validate() const;
};

struct Cell {
  int trials = 0;
  int successes = 0;
  // Matrix cells: each success's settle time [s], when it entered the tolerance for good (the
  // start of the stretch inside that lasts to the horizon; 0 when it never left). A success that
  // settles late, e.g. after a lost first swing, shows here and not in the rate.
  std::vector<double> settle_s;
  double rate() const { return trials ? static_cast<double>(successes) / trials : 0.0; }
  double settle_median_s() const;  // NaN without a success
  double settle_max_s() const;     // NaN without a success
};

// Where the mean reward goes: the reward episodes' per-step reward second by second, the
// factors of Eq. (16) second by second and over their last hold_s, the return per target and the episodes a limit
// ended. A step after an episode ended counts 0 in the per-second means (that is its loss).
struct RewardBreakdown {
  std::vector<double> per_second;      // mean per-step reward in each second of the episode
  // Eq. (16)'s seven factors (u, theta, alpha, beta, theta', alpha', beta'), each averaged over
  // the steps of each second that an episode was still running (which factor costs the reward
  // while the transition is under way).
  std::vector<std::array<double, 7>> per_second_factors;
  std::array<double, 7> final_factors{};  // u, theta, alpha, beta, theta', alpha', beta' (means)
  double final_reward = 0;             // mean per-step reward over the last hold_s (survivors)
  std::array<double, 4> return_by_target{};  // mean return toward EP0..EP3 (0 where none)
  std::array<int, 4> episodes_by_target{};
  int terminated = 0;                  // episodes a limit ended
  std::vector<double> episode_returns; // each episode's return, in episode order
};

// The statistic the paper's 897 is (§3.3, Fig. 6): the average reward of each 10 episodes in
// turn, training stopping when it first reached 897. Here: the means of consecutive blocks of
// `block` episodes (the rest left out) of `returns`, with the per-episode spread.
struct BlockMeans {
  int blocks = 0;
  double max_mean = 0;        // the largest block mean
  double share_at_least = 0;  // of the blocks, those whose mean is >= the threshold
  double episode_std = 0;     // standard deviation of single episodes' returns
};
// Errors: block < 1, or fewer returns than one block.
Result<BlockMeans> block_means(const std::vector<double>& returns, int block, double threshold);

struct EvalReport {
  std::array<std::array<Cell, 4>, 4> matrix{};   // [from][to]
  double mean_reward = 0;                         // over reward_episodes Eq. (15) episodes
  int reward_episodes = 0;                        // 0: not measured (robustness conditions)
  RewardBreakdown reward_breakdown;               // of those episodes
  std::array<std::array<Cell, 2>, 4> recovery{};  // [equilibrium][0: alpha', 1: beta']
  double worst_transition_rate() const;           // min over the 12 off-diagonal cells
  double worst_hold_rate() const;                 // min over the 4 diagonal cells
  double worst_cell_rate() const { return std::min(worst_transition_rate(), worst_hold_rate()); }
};

// Errors: invalid options, or a policy whose observation size does not fit its encoding.
Result<EvalReport> evaluate(policy::Policy& policy, const EvalOptions& options);

// The reward part of evaluate() alone, for optimisers (libs/es): the mean return of
// options.reward_episodes episodes of options.env's start distribution (Eq. 15, and
// EnvOptions::start's extra starts) with random targets, instance k drawn from Rng(env_seed + k).
// Errors: as evaluate().
Result<double> mean_return(policy::Policy& policy, const EvalOptions& options, std::uint64_t env_seed);

// A robustness condition: the deployed-path options the matrix and recovery run under. They
// replace those of EvalOptions::env; everything else (parameters, limits, seed) stays.
struct Condition {
  std::string name;   // file-name safe: "nominal", "params10", "encoders", "latency1ms", ...
  std::string label;  // for people: "params +-10 %"
  env::Encoders encoders;
  int latency_steps = 0;
  double param_spread = 0.0;
};
// Issue 7's list: nominal, parameters +-10 %, the rig's encoders, 1 ms and 2 ms of latency, and
// all combined (+-10 %, encoders, 2 ms); latency in physics steps of `e.dt`.
std::vector<Condition> robustness_conditions(const env::EnvOptions& e);

struct ConditionReport {
  Condition condition;
  EvalReport report;  // matrix and recovery; no mean reward
};
// The matrix and recovery under each condition, with the same seed (the same start
// perturbations) for all, so that the conditions differ only in what they change.
// Errors: as evaluate().
Result<std::vector<ConditionReport>> evaluate_robustness(policy::Policy& policy, const EvalOptions& options,
                                                         const std::vector<Condition>& conditions);

// report.json: the report, the rule and options it was made with, and the robustness section
// when `robustness` is not empty.
std::string to_json(const EvalReport& report, const EvalOptions& o, const std::string& policy_path,
                    const std::vector<ConditionReport>& robustness = {});

}  // namespace rdip::eval
