#include "eval/evaluator.h"

#include "core/json_text.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <thread>
#include <vector>

#include "core/format.h"
#include "core/json_text.h"
#include "core/rng.h"
#include "env/batch_env.h"
#include "env/reward.h"
#include "mpc/planned_controller.h"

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

namespace {

// Instances stepped with the policy for a fixed number of agent steps. An instance whose episode
// ends (a limit violated, or a non-finite state) has failed and is not looked at again; the
// environment's own time limit is set past the horizon so that it never resets one mid-trial.
class Rollout {
 public:
  // With `lqr` the policy's action is replaced by the LQR's wherever the instance's catch switch
  // says so (the deployed controller); without, the policy alone.
  Rollout(policy::Policy& policy, env::BatchEnv env, const control::LqrController* lqr = nullptr,
          const control::PolicyControllerOptions& catch_options = {})
      : policy_(policy), env_(std::move(env)), lqr_(lqr), switches_(env_.size(), control::CatchSwitch(catch_options)),
        alive_(env_.size(), 1), inside_(env_.size(), 0), returns_(env_.size(), 0.0), actions_(env_.size()) {}

  env::BatchEnv& env() { return env_; }

  // Plan every action (the controller's action as the prior) with these planners, one per
  // thread; each plan's noise from (seed, instance, step).
  void plan_with(std::vector<mpc::PlannedController>* planners, std::uint64_t seed) {
    planners_ = planners, plan_seed_ = seed;
  }

  // Also accumulate the reward breakdown (reward episodes only): steps from `final_from` on
  // count toward the final factors.
  void track(RewardBreakdown* b, int final_from) { breakdown_ = b, final_from_ = final_from; }

  // Steps `steps` agent steps; counts, per instance, the trailing steps within tolerance of
  // `targets[i]` (reset to 0 whenever it leaves).
  void run(int steps, const std::vector<Equilibrium>& targets, const Tolerance& tol) {
    env::StepOutput out;
    for (int k = 0; k < steps; ++k) {
      policy_.act(env_.observations(), env_.size(), actions_.data());
      if (lqr_)
        for (int i = 0; i < env_.size(); ++i)
          if (alive_[i])
            actions_[i] = control::apply_catch(switches_[i], *lqr_, env_.measured(i), targets[i], env_.options().u_max,
                                               actions_[i]);
      if (planners_) plan(targets);
      ++steps_run_;
      env_.step(actions_.data(), out);
      held_ = actions_;
      for (int i = 0; i < env_.size(); ++i) {
        if (!alive_[i]) continue;
        returns_[i] += out.reward[i];
        // A step that ended the episode may leave the instance at its next start: no factors.
        if (breakdown_) add_to_per_second(k, i, out.reward[i], out.done(i) ? nullptr : &targets[i]);
        if (out.done(i)) {
          alive_[i] = 0;
          if (breakdown_ && out.end[i] == env::EndReason::kTerminated) ++breakdown_->terminated;
          continue;
        }
        inside_[i] = within(env_.state(i), targets[i], tol) ? inside_[i] + 1 : 0;
        if (breakdown_ && k >= final_from_) add_to_final(i, out.reward[i], targets[i]);
      }
    }
  }
  // The breakdown's sums turned into means; call once after the last run().
  void finish_breakdown(const std::vector<Equilibrium>& targets) {
    if (!breakdown_) return;
    RewardBreakdown& b = *breakdown_;
    const int per_s = steps_per_second();
    for (std::size_t s = 0; s < b.per_second.size(); ++s) {
      b.per_second[s] /= double(env_.size()) * per_s;
      if (factor_steps_[s] > 0)
        for (double& f : b.per_second_factors[s]) f /= factor_steps_[s];
    }
    if (final_steps_ > 0) {
      for (double& f : b.final_factors) f /= final_steps_;
      b.final_reward /= final_steps_;
    }
    for (int i = 0; i < env_.size(); ++i) {
      const int t = static_cast<int>(targets[i]);
      b.return_by_target[t] += returns_[i], ++b.episodes_by_target[t];
    }
    b.episode_returns = returns_;
    for (int t = 0; t < 4; ++t)
      if (b.episodes_by_target[t]) b.return_by_target[t] /= b.episodes_by_target[t];
  }
  bool alive(int i) const { return alive_[i] != 0; }
  int inside(int i) const { return inside_[i]; }
  void reset_inside(int i) { inside_[i] = 0; }
  double episode_return(int i) const { return returns_[i]; }

 private:
  int steps_per_second() const {
    return std::max(1, static_cast<int>(std::llround(1.0 / (env_.options().dt * env_.options().substeps))));
  }
  // The step's factors, from the state it ended in (as the reward) under the action it applied.
  std::array<double, 7> factors(int i, Equilibrium target) const {
    const double u = std::clamp(static_cast<double>(actions_[i]), -1.0, 1.0) * env_.options().u_max;
    const env::RewardFactors f = env::reward_factors(env_.state(i), u, target);
    return {f.u, f.theta, f.alpha, f.beta, f.dtheta, f.dalpha, f.dbeta};
  }
  void add_to_per_second(int k, int i, double r, const Equilibrium* target) {
    RewardBreakdown& b = *breakdown_;
    const std::size_t sec = static_cast<std::size_t>(k / steps_per_second());
    if (b.per_second.size() <= sec) {
      b.per_second.resize(sec + 1, 0.0);
      b.per_second_factors.resize(sec + 1, std::array<double, 7>{});
      factor_steps_.resize(sec + 1, 0);
    }
    b.per_second[sec] += r;
    if (!target) return;
    const std::array<double, 7> fs = factors(i, *target);
    for (int j = 0; j < 7; ++j) b.per_second_factors[sec][j] += fs[j];
    ++factor_steps_[sec];
  }
  void add_to_final(int i, double r, Equilibrium target) {
    RewardBreakdown& b = *breakdown_;
    const std::array<double, 7> fs = factors(i, target);
    for (int j = 0; j < 7; ++j) b.final_factors[j] += fs[j];
    b.final_reward += r;
    ++final_steps_;
  }

  // The planned actions of this step's live instances, in contiguous shares over the planners.
  void plan(const std::vector<Equilibrium>& targets) {
    const int n = env_.size(), T = static_cast<int>(planners_->size());
    auto share = [&](int j) {
      mpc::PlannedController& pc = (*planners_)[static_cast<std::size_t>(j)];
      for (int i = j * n / T; i < (j + 1) * n / T; ++i) {
        if (!alive_[i]) continue;
        const bool locked = lqr_ && switches_[i].lqr_active();
        const std::uint64_t seed = plan_seed(i);
        actions_[i] = static_cast<float>(pc.act(env_.measured(i), targets[i], actions_[i], locked, seed, held_[i]));
      }
    };
    std::vector<std::thread> pool;
    for (int j = 1; j < T; ++j) pool.emplace_back(share, j);
    share(0);
    for (auto& t : pool) t.join();
  }
  std::uint64_t plan_seed(int i) const {  // splitmix64 of (seed, instance, step)
    std::uint64_t z = plan_seed_ + 0x9E3779B97F4A7C15ULL * (1 + static_cast<std::uint64_t>(i)) +
                      0xD1B54A32D192ED03ULL * static_cast<std::uint64_t>(steps_run_);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }

  policy::Policy& policy_;
  env::BatchEnv env_;
  const control::LqrController* lqr_;
  std::vector<mpc::PlannedController>* planners_ = nullptr;
  std::uint64_t plan_seed_ = 0;
  long steps_run_ = 0;
  std::vector<control::CatchSwitch> switches_;
  std::vector<char> alive_;
  std::vector<int> inside_;
  std::vector<double> returns_;
  std::vector<float> actions_;
  std::vector<float> held_ = std::vector<float>(static_cast<std::size_t>(env_.size()), 0.0f);  // last applied
  RewardBreakdown* breakdown_ = nullptr;
  int final_from_ = 0;
  long final_steps_ = 0;
  std::vector<long> factor_steps_;  // per second: the steps its factor sums hold
};

State perturbed(Equilibrium ep, const EvalOptions& o, Rng& r) {
  State x = model::equilibrium_state(ep);
  const double a = o.start_angle_noise, v = o.start_rate_noise;
  x.theta += r.uniform(-a, a), x.alpha += r.uniform(-a, a), x.beta += r.uniform(-a, a);
  x.dtheta += r.uniform(-v, v), x.dalpha += r.uniform(-v, v), x.dbeta += r.uniform(-v, v);
  return x;
}

int steps_of(double seconds, const env::EnvOptions& e) {
  return static_cast<int>(std::llround(seconds / (e.dt * e.substeps)));
}

// The options as the policy needs them (its observation encoding, rate scale and action scale)
// and the deployed controller's LQR when asked for.
struct Prepared {
  EvalOptions o;
  std::optional<control::LqrController> lqr;
  std::vector<mpc::PlannedController> planners;  // with o.plan: one per plan thread
  const control::LqrController* catcher() const { return lqr ? &*lqr : nullptr; }
  // A rollout of the prepared controller (planned when asked for; `tag` tells its plans' seeds
  // from another rollout's of the same evaluation).
  Rollout rollout(policy::Policy& policy, env::BatchEnv env, std::uint64_t tag) {
    Rollout roll(policy, std::move(env), catcher(), o.catch_options);
    if (!planners.empty()) roll.plan_with(&planners, o.seed * 0x9E3779B97F4A7C15ULL + tag);
    return roll;
  }
};

Result<Prepared> prepare(const policy::Policy& policy, const EvalOptions& options) {
  if (auto p = options.validate(); !p.empty()) return Error{"evaluation options: " + join_problems(p)};
  Prepared prep{options, std::nullopt, {}};
  EvalOptions& o = prep.o;
  const policy::PolicyInfo& info = policy.info();
  o.env.ep_encoding = info.ep_encoding;
  o.env.rate_scale = info.rate_scale;
  o.env.u_max = info.u_max;
  if (policy.obs_size() != policy::observation_size(o.env.ep_encoding) || policy.act_size() != 1)
    return Error{"policy takes " + std::to_string(policy.obs_size()) + " observations and gives " +
                 std::to_string(policy.act_size()) + " actions; the environment has " +
                 std::to_string(policy::observation_size(o.env.ep_encoding)) + " and 1"};
  if (o.lqr_catch) {
    auto c = control::catch_lqr(o.env, o.catch_options, o.lqr);
    if (!c) return Error{c.message()};
    prep.lqr.emplace(std::move(*c));
  }
  if (o.plan) {
    // The plans' model is the controller's, as the catch's LQR (Table 2 unless it is told the
    // rig's): it does not know the plant's parameters (--params, --set, the spread are the plant's).
    env::EnvOptions plan_env = o.env;
    plan_env.params = o.catch_options.lqr_model;
    for (int j = 0; j < o.plan_threads; ++j) {
      auto pc = mpc::PlannedController::create(policy, plan_env, *o.plan, prep.catcher(), o.catch_options);
      if (!pc) return Error{pc.message()};
      prep.planners.push_back(std::move(*pc));
    }
  }
  return prep;
}

// The mean return of o.reward_episodes episodes of the environment's start distribution with
// random targets, instance k drawn from Rng(env_seed + k); their breakdown into `b` if given.
Result<double> reward_episodes(policy::Policy& policy, Prepared& prep, std::uint64_t env_seed,
                               RewardBreakdown* b) {
  const EvalOptions& o = prep.o;
  env::EnvOptions e = o.env;
  e.seed = env_seed;
  auto env = env::BatchEnv::create(e, o.reward_episodes);
  if (!env) return Error{env.message()};
  Rollout roll = prep.rollout(policy, std::move(*env), 2);
  std::vector<Equilibrium> targets(o.reward_episodes);
  for (int i = 0; i < o.reward_episodes; ++i) targets[i] = roll.env().target(i);
  if (b) roll.track(b, e.episode_steps - steps_of(o.hold_s, e));
  roll.run(e.episode_steps, targets, o.tolerance);
  roll.finish_breakdown(targets);
  double sum = 0;
  for (int i = 0; i < o.reward_episodes; ++i) sum += roll.episode_return(i);
  return sum / o.reward_episodes;
}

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

// "[[v, v, v, v], ...]" (4 x 4) or "[[a, b], ...]" (4 x 2): `value` of each cell in `format`,
// null where it is NaN (a settle time without a success).
template <std::size_t Cols, typename Value>
std::string cell_rows(const std::array<std::array<Cell, Cols>, 4>& cells, const char* row_sep, const char* format,
                      Value value) {
  std::string s = "[";
  char buf[32];
  for (int i = 0; i < 4; ++i) {
    s += i ? row_sep : "";
    s += "[";
    for (std::size_t j = 0; j < Cols; ++j) {
      const double v = value(cells[i][j]);
      s += j ? ", " : "";
      if (std::isnan(v)) {
        s += "null";
      } else {
        std::snprintf(buf, sizeof buf, format, v);
        s += buf;
      }
    }
    s += "]";
  }
  return s + "]";
}

// Success rates of a matrix or of recovery.
template <std::size_t Cols>
std::string rate_rows(const std::array<std::array<Cell, Cols>, 4>& cells, const char* row_sep) {
  return cell_rows(cells, row_sep, "%.4f", [](const Cell& c) { return c.rate(); });
}

// The deployed-path options an evaluation ran under.
// `"key": {"NAME": value, ...},\n` for the fields of `p` that differ from Table 2; "" when none
// (a report on Table 2 reads as it always has).
std::string params_off_table2_json(const char* key, const model::Params& p) {
  const model::Params table2;
  std::string fields;
  for (const model::FieldInfo& f : model::param_fields()) {
    if (p.*f.member == table2.*f.member) continue;
    char buf[96];
    std::snprintf(buf, sizeof buf, "%s\"%.*s\": %.10g", fields.empty() ? "" : ", ", static_cast<int>(f.name.size()),
                  f.name.data(), p.*f.member);
    fields += buf;
  }
  return fields.empty() ? "" : "  \"" + std::string(key) + "\": {" + fields + "},\n";
}

std::string deployed_path_json(const env::Encoders& e, int latency_steps, double dt, double spread) {
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "\"encoder_counts\": [%d, %d, %d], \"rate_window\": %d, \"latency_ms\": %g, \"param_spread\": %g, "
                "\"rates\": \"%s\"",
                e.counts_theta, e.counts_alpha, e.counts_beta, e.rate_window, latency_steps * dt * 1e3, spread,
                env::rate_estimate_name(e.rates));
  std::string out = buf;
  if (e.rates == env::RateEstimate::kObserver) out += ", \"observer_bandwidth\": " + format_number(e.observer_bandwidth);
  return out;
}

std::string numbers(const double* v, std::size_t n) {
  std::string s = "[";
  char buf[32];
  for (std::size_t i = 0; i < n; ++i) {
    std::snprintf(buf, sizeof buf, "%s%.4f", i ? ", " : "", v[i]);
    s += buf;
  }
  return s + "]";
}

constexpr int kPaperBlock = 10;         // the paper averages every 10 episodes (Fig. 6)
constexpr double kPaperReward = 897.0;  // and stopped training when that average reached 897

std::string breakdown_json(const RewardBreakdown& b, double hold_s) {
  // Eq. (16)'s factors in RewardFactors' order, as both factor entries name them.
  const std::string names = "{\"names\": [\"u\", \"theta\", \"alpha\", \"beta\", \"dtheta\", \"dalpha\", \"dbeta\"], \"means\": ";
  char buf[256];
  std::snprintf(buf, sizeof buf, "{\"terminated_episodes\": %d, \"final_s\": %g, \"final_reward_per_step\": %.4f,\n", b.terminated,
                hold_s, b.final_reward);
  std::string s = buf;
  s += "    \"per_second_reward_per_step\": " + numbers(b.per_second.data(), b.per_second.size()) + ",\n";
  s += "    \"per_second_factors\": " + names + "[";
  for (std::size_t t = 0; t < b.per_second_factors.size(); ++t)
    s += (t ? ", " : "") + numbers(b.per_second_factors[t].data(), 7);
  s += "]},\n";
  s += "    \"final_factors\": " + names +
       numbers(b.final_factors.data(), 7) + "},\n";
  s += "    \"return_by_target\": " + numbers(b.return_by_target.data(), 4) + ", \"episodes_by_target\": [";
  for (int t = 0; t < 4; ++t) s += (t ? ", " : "") + std::to_string(b.episodes_by_target[t]);
  s += "]";
  if (auto m = block_means(b.episode_returns, kPaperBlock, kPaperReward)) {
    std::snprintf(buf, sizeof buf,
                  ",\n    \"episode_return_std\": %.2f, \"paper_statistic\": {\"block_episodes\": %d, \"blocks\": %d, "
                  "\"max_block_mean\": %.2f, \"share_of_blocks_at_least_%g\": %.4f}",
                  m->episode_std, kPaperBlock, m->blocks, m->max_mean, kPaperReward, m->share_at_least);
    s += buf;
  }
  return s + "}";
}

}  // namespace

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
  return run_evaluation(policy, options, true);
}

Result<double> mean_return(policy::Policy& policy, const EvalOptions& options, std::uint64_t env_seed) {
  auto prepared = prepare(policy, options);
  if (!prepared) return Error{prepared.message()};
  return reward_episodes(policy, *prepared, env_seed, nullptr);
}

std::vector<Condition> robustness_conditions(const env::EnvOptions& e) {
  const int one_ms = env::latency_steps_for(1.0, e.dt);
  Condition nominal{"nominal", "nominal", {}, 0, 0.0};
  Condition params = nominal, encoders = nominal, lat1 = nominal, lat2 = nominal, all = nominal;
  params.name = "params10", params.label = "params +-10 %", params.param_spread = 0.1;
  encoders.name = "encoders", encoders.label = "encoders", encoders.encoders = env::rig_encoders();
  lat1.name = "latency1ms", lat1.label = "latency 1 ms", lat1.latency_steps = one_ms;
  lat2.name = "latency2ms", lat2.label = "latency 2 ms", lat2.latency_steps = 2 * one_ms;
  all.name = "combined", all.label = "combined (+-10 %, encoders, 2 ms)", all.param_spread = 0.1;
  all.encoders = env::rig_encoders(), all.latency_steps = 2 * one_ms;
  return {nominal, params, encoders, lat1, lat2, all};
}

Result<std::vector<ConditionReport>> evaluate_robustness(policy::Policy& policy, const EvalOptions& options,
                                                         const std::vector<Condition>& conditions) {
  std::vector<ConditionReport> out;
  for (const Condition& c : conditions) {
    EvalOptions o = options;
    o.env.encoders = c.encoders;
    o.env.latency_steps = c.latency_steps;
    o.env.param_spread = c.param_spread;
    auto r = run_evaluation(policy, o, false);
    if (!r) return Error{c.name + ": " + r.message()};
    out.push_back({c, *r});
  }
  return out;
}

std::string to_json(const EvalReport& report, const EvalOptions& o, const std::string& policy_path,
                    const std::vector<ConditionReport>& robustness) {
  const EvalReport& r = report;
  std::string s = "{\n  \"policy\": " + json_string(policy_path) + ",\n";
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "  \"success_rule\": {\"angle_tol_rad\": %g, \"rate_tol_rad_s\": %g, \"arm_speed_tol_rad_s\": %g, "
                "\"horizon_s\": %g, \"hold_s\": %g, \"start_angle_noise_rad\": %g, \"start_rate_noise_rad_s\": %g},\n",
                o.tolerance.angle, o.tolerance.rate, o.tolerance.arm_speed, o.horizon_s, o.hold_s,
                o.start_angle_noise, o.start_rate_noise);
  s += buf;
  s += "  \"deployed_path\": {" +
       deployed_path_json(o.env.encoders, o.env.latency_steps, o.env.dt, o.env.param_spread) + "},\n";
  std::snprintf(buf, sizeof buf,
                "  \"controller\": \"%s\", \"catch_rule\": \"%s\", \"catch_angle_rad\": %g, \"catch_rate_rad_s\": %g, "
                "\"catch_level\": %g,\n  \"lqr_q\": [%g, %g, %g, %g, %g, %g], \"lqr_r\": %g,\n",
                o.lqr_catch ? "policy + LQR catch" : "policy",
                o.catch_options.rule == control::CatchRule::kLevel ? "level" : "box", o.catch_options.catch_angle,
                o.catch_options.catch_rate, o.catch_options.catch_level, o.lqr.q[0], o.lqr.q[1], o.lqr.q[2], o.lqr.q[3],
                o.lqr.q[4], o.lqr.q[5], o.lqr.r);
  s += buf;
  s += params_off_table2_json("plant_params_off_table2", o.env.params);
  if (o.lqr_catch || o.plan) s += params_off_table2_json("controller_params_off_table2", o.catch_options.lqr_model);
  if (o.plan) {
    std::snprintf(buf, sizeof buf,
                  "  \"planning\": {\"samples\": %d, \"horizon_steps\": %d, \"sigma\": %g, \"temperature\": %g, "
                  "\"iterations\": %d, \"knot_steps\": %d},\n",
                  o.plan->samples, o.plan->horizon, o.plan->sigma, o.plan->temperature, o.plan->iterations,
                  o.plan->knot_steps);
    s += buf;
  } else {
    s += "  \"planning\": null,\n";
  }
  s += "  \"trials\": " + std::to_string(o.trials) + ",\n  \"matrix\": " + rate_rows(r.matrix, ",\n             ");
  s += ",\n  \"settle_median_s\": " +
       cell_rows(r.matrix, ",\n                      ", "%.3f", [](const Cell& c) { return c.settle_median_s(); });
  s += ",\n  \"settle_max_s\": " +
       cell_rows(r.matrix, ",\n                   ", "%.3f", [](const Cell& c) { return c.settle_max_s(); });
  std::snprintf(buf, sizeof buf,
                ",\n  \"matrix_rows\": \"from EP0..EP3\", \"matrix_cols\": \"to EP0..EP3\",\n"
                "  \"worst_transition\": %.4f,\n  \"worst_hold\": %.4f,\n"
                "  \"mean_reward\": %.2f,\n  \"reward_episodes\": %d,\n  \"reward_form\": \"%s\",\n",
                r.worst_transition_rate(), r.worst_hold_rate(), r.mean_reward, r.reward_episodes,
                o.env.reward == env::RewardForm::kPrinted ? "printed" : "corrected");
  s += buf;
  std::snprintf(buf, sizeof buf,
                "  \"recovery\": {\"impulse_dalpha\": %g, \"impulse_dbeta\": %g, \"impulse_spread\": %g, "
                "\"recover_s\": %g, \"rates\": ",
                o.impulse_dalpha, o.impulse_dbeta, o.impulse_spread, o.recover_s);
  s += buf + rate_rows(r.recovery, ", ") + "}";
  if (r.reward_episodes > 0) s += ",\n  \"reward_breakdown\": " + breakdown_json(r.reward_breakdown, o.hold_s);
  if (!robustness.empty()) {
    s += ",\n  \"robustness\": {\"recovery_rates\": \"[EP][alpha', beta' impulse]\", \"conditions\": [";
    for (std::size_t k = 0; k < robustness.size(); ++k) {
      const Condition& c = robustness[k].condition;
      const EvalReport& cr = robustness[k].report;
      s += k ? ",\n" : "\n";
      s += "    {\"name\": " + json_string(c.name) + ", \"label\": " + json_string(c.label) + ", " +
           deployed_path_json(c.encoders, c.latency_steps, o.env.dt, c.param_spread) + ",\n     \"matrix\": " +
           rate_rows(cr.matrix, ", ");
      std::snprintf(buf, sizeof buf, ",\n     \"worst_transition\": %.4f, \"worst_hold\": %.4f, \"recovery_rates\": ",
                    cr.worst_transition_rate(), cr.worst_hold_rate());
      s += buf + rate_rows(cr.recovery, ", ") + "}";
    }
    s += "\n  ]}";
  }
  return s + "\n}\n";
}

}  // namespace rdip::eval
