#include "eval/rollout.h"

#include <algorithm>
#include <cmath>
#include <thread>

#include "env/reward.h"

namespace rdip::eval::detail {

using model::Equilibrium;
using model::State;

void Rollout::run(int steps, const std::vector<Equilibrium>& targets, const Tolerance& tol) {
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

void Rollout::finish_breakdown(const std::vector<Equilibrium>& targets) {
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

int Rollout::steps_per_second() const {
  return std::max(1, static_cast<int>(std::llround(1.0 / (env_.options().dt * env_.options().substeps))));
}

std::array<double, 7> Rollout::factors(int i, Equilibrium target) const {
  const double u = std::clamp(static_cast<double>(actions_[i]), -1.0, 1.0) * env_.options().u_max;
  const env::RewardFactors f = env::reward_factors(env_.state(i), u, target);
  return {f.u, f.theta, f.alpha, f.beta, f.dtheta, f.dalpha, f.dbeta};
}

void Rollout::add_to_per_second(int k, int i, double r, const Equilibrium* target) {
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

void Rollout::add_to_final(int i, double r, Equilibrium target) {
  RewardBreakdown& b = *breakdown_;
  const std::array<double, 7> fs = factors(i, target);
  for (int j = 0; j < 7; ++j) b.final_factors[j] += fs[j];
  b.final_reward += r;
  ++final_steps_;
}

void Rollout::plan(const std::vector<Equilibrium>& targets) {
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

std::uint64_t Rollout::plan_seed(int i) const {
  std::uint64_t z = plan_seed_ + 0x9E3779B97F4A7C15ULL * (1 + static_cast<std::uint64_t>(i)) +
                    0xD1B54A32D192ED03ULL * static_cast<std::uint64_t>(steps_run_);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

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

Rollout Prepared::rollout(policy::Policy& policy, env::BatchEnv env, std::uint64_t tag) {
  Rollout roll(policy, std::move(env), catcher(), o.catch_options);
  if (!planners.empty()) roll.plan_with(&planners, o.seed * 0x9E3779B97F4A7C15ULL + tag);
  return roll;
}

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

Result<double> reward_episodes(policy::Policy& policy, Prepared& prep, std::uint64_t env_seed, RewardBreakdown* b) {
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

}  // namespace rdip::eval::detail
