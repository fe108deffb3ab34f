// The evaluation (evaluator.h): the options' checks, the transition matrix, the mean reward and
// recovery from the rollouts of rollout.h, and their scores (rates, settle times, block means).
// The robustness sweep is in robustness.cpp, the report in report_json.cpp.
#include "eval/evaluator.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/rng.h"
#include "env/batch_env.h"
#include "eval/rollout.h"

namespace rdip::eval {

using model::Equilibrium;
using model::State;

double Cell::settle_median_s() const {
  if (settle_s.empty()) return std::nan("");
  std::vector<double> v = settle_s;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double Cell::settle_max_s() const {
  return settle_s.empty() ? std::nan("") : *std::max_element(settle_s.begin(), settle_s.end());
}

std::vector<std::string> EvalOptions::validate() const {
  std::vector<std::string> p = env.validate();
  // Bounded so that the episodes' step counts and the batch's size stay within an int.
  if (trials < 1 || trials > kMaxTrials)
    p.push_back("trials must be in [1, " + std::to_string(kMaxTrials) + "], got " + std::to_string(trials));
  if (reward_episodes < 1 || reward_episodes > kMaxRewardEpisodes)
    p.push_back("reward_episodes must be in [1, " + std::to_string(kMaxRewardEpisodes) + "], got " + std::to_string(reward_episodes));
  constexpr double kMaxSeconds = 3600;
  if (!(horizon_s > hold_s) || !(hold_s > 0) || !(horizon_s <= kMaxSeconds))
    p.push_back("need horizon_s > hold_s > 0, horizon_s at most 3600 s");
  if (!(recover_s > 0) || !(settle_s >= 0) || !(recover_s <= kMaxSeconds) || !(settle_s <= kMaxSeconds))
    p.push_back("need recover_s > 0 and settle_s >= 0, each at most 3600 s");
  if (!std::isfinite(impulse_dalpha) || !std::isfinite(impulse_dbeta)) p.push_back("impulse_dalpha and impulse_dbeta must be finite");
  if (!(impulse_spread >= 0 && impulse_spread <= 1)) p.push_back("impulse_spread must be in [0, 1]");
  if (!(tolerance.angle > 0) || !(tolerance.rate > 0) || !(tolerance.arm_speed > 0))
    p.push_back("tolerances must be > 0");
  if (start_angle_noise < 0 || start_rate_noise < 0) p.push_back("start noise must be >= 0");
  if (lqr_catch) {
    for (auto& q : catch_options.validate()) p.push_back(q);
    for (auto& q : lqr.validate()) p.push_back(q);
  }
  if (plan)
    for (auto& q : plan->validate()) p.push_back("plan: " + q);
  if (plan_threads < 1 || plan_threads > kMaxPlanThreads)
    p.push_back("plan_threads must be in [1, " + std::to_string(kMaxPlanThreads) + "], got " + std::to_string(plan_threads));
  return p;
}

double EvalReport::worst_transition_rate() const {
  double w = 1.0;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      if (i != j) w = std::min(w, matrix[i][j].rate());
  return w;
}

double EvalReport::worst_hold_rate() const {
  double w = 1.0;
  for (int i = 0; i < 4; ++i) w = std::min(w, matrix[i][i].rate());
  return w;
}

namespace detail {

// The matrix, the mean reward (unless !with_reward) and recovery, in that order from one Rng.
Result<EvalReport> run_evaluation(policy::Policy& policy, const EvalOptions& options, bool with_reward) {
  auto prepared = prepare(policy, options);
  if (!prepared) return Error{prepared.message()};
  const EvalOptions& o = prepared->o;
  const int horizon = steps_of(o.horizon_s, o.env), hold = steps_of(o.hold_s, o.env);
  Rng rng(o.seed);
  EvalReport report;

  {  // The transition matrix: 16 cells x trials instances in one batch.
    env::EnvOptions e = o.env;
    e.episode_steps = horizon + 1;
    e.seed = o.seed;
    const int n = 16 * o.trials;
    auto env = env::BatchEnv::create(e, n);
    if (!env) return Error{env.message()};
    Rollout roll = prepared->rollout(policy, std::move(*env), 1);
    std::vector<Equilibrium> targets(n);
    for (int i = 0; i < n; ++i) {
      const int cell = i / o.trials;
      const auto from = static_cast<Equilibrium>(cell / 4);
      targets[i] = static_cast<Equilibrium>(cell % 4);
      roll.env().reset_to(i, perturbed(from, o, rng), targets[i]);
    }
    roll.run(horizon, targets, o.tolerance);
    for (int i = 0; i < n; ++i) {
      const int cell = i / o.trials;
      Cell& c = report.matrix[cell / 4][cell % 4];
      ++c.trials;
      if (roll.alive(i) && roll.inside(i) >= hold) {
        ++c.successes;
        c.settle_s.push_back((horizon - roll.inside(i)) * e.dt * e.substeps);
      }
    }
  }

  if (with_reward) {  // Mean episode reward over Eq. (15) starts and random targets, as in training.
    // Instance k's episode is drawn from seed e.seed + k (env::BatchEnv), so the seeds of two
    // evaluations must lie further apart than their episode counts: seed S draws instances
    // 1000003 (S + 1) + k, disjoint from another seed's for up to 1000003 episodes (before
    // session 7 it was 1000003 + S + k: seeds 0 and 7 shared all but 7 of their episodes).
    auto mean = reward_episodes(policy, *prepared, 1000003 * (o.seed + 1), &report.reward_breakdown);
    if (!mean) return Error{mean.message()};
    report.mean_reward = *mean;
    report.reward_episodes = o.reward_episodes;
  }

  {  // Recovery from an impulse on alpha' or beta' at each equilibrium.
    env::EnvOptions e = o.env;
    const int settle = steps_of(o.settle_s, e), after = steps_of(o.recover_s + o.hold_s, e);
    e.episode_steps = settle + after + 1;
    e.seed = o.seed + 2000003;
    const int n = 8 * o.trials;
    auto env = env::BatchEnv::create(e, n);
    if (!env) return Error{env.message()};
    Rollout roll = prepared->rollout(policy, std::move(*env), 3);
    std::vector<Equilibrium> targets(n);
    for (int i = 0; i < n; ++i) {
      targets[i] = static_cast<Equilibrium>(i / (2 * o.trials));
      roll.env().reset_to(i, perturbed(targets[i], o, rng), targets[i]);
    }
    roll.run(settle, targets, o.tolerance);
    for (int i = 0; i < n; ++i) {
      State x = roll.env().state(i);
      const bool on_beta = (i / o.trials) % 2 == 1;
      // The spread's draws come after every start's, and only with a spread (without one the
      // generator's sequence is as before it existed).
      const double scale = o.impulse_spread > 0 ? rng.uniform(1 - o.impulse_spread, 1 + o.impulse_spread) : 1.0;
      (on_beta ? x.dbeta : x.dalpha) += scale * (on_beta ? o.impulse_dbeta : o.impulse_dalpha);
      roll.env().set_state(i, x);  // the same episode: its parameters and sensors go on
      roll.reset_inside(i);
    }
    roll.run(after, targets, o.tolerance);
    for (int i = 0; i < n; ++i) {
      Cell& c = report.recovery[i / (2 * o.trials)][(i / o.trials) % 2];
      ++c.trials;
      if (roll.alive(i) && roll.inside(i) >= hold) ++c.successes;
    }
  }
  return report;
}

}  // namespace detail

Result<BlockMeans> block_means(const std::vector<double>& returns, int block, double threshold) {
  if (block < 1) return Error{"block must be >= 1, got " + std::to_string(block)};
  if (returns.size() < static_cast<std::size_t>(block))
    return Error{std::to_string(returns.size()) + " episode returns are fewer than one block of " + std::to_string(block)};
  BlockMeans m;
  m.blocks = static_cast<int>(returns.size() / static_cast<std::size_t>(block));
  m.max_mean = -1e300;
  int hits = 0;
  for (int k = 0; k < m.blocks; ++k) {
    double sum = 0;
    for (int i = 0; i < block; ++i) sum += returns[static_cast<std::size_t>(k * block + i)];
    const double mean = sum / block;
    m.max_mean = std::max(m.max_mean, mean);
    hits += mean >= threshold;
  }
  m.share_at_least = static_cast<double>(hits) / m.blocks;
  double mean = 0, sq = 0;
  for (double r : returns) mean += r;
  mean /= static_cast<double>(returns.size());
  for (double r : returns) sq += (r - mean) * (r - mean);
  m.episode_std = returns.size() > 1 ? std::sqrt(sq / static_cast<double>(returns.size() - 1)) : 0.0;
  return m;
}

Result<EvalReport> evaluate(policy::Policy& policy, const EvalOptions& options) {
  return detail::run_evaluation(policy, options, true);
}

Result<double> mean_return(policy::Policy& policy, const EvalOptions& options, std::uint64_t env_seed) {
  auto prepared = detail::prepare(policy, options);
  if (!prepared) return Error{prepared.message()};
  return detail::reward_episodes(policy, *prepared, env_seed, nullptr);
}

}  // namespace rdip::eval
