#include "mpc/mppi.h"
#include "core/check_range.h"
#include "core/format.h"

#include <algorithm>
#include <cmath>

namespace rdip::mpc {

std::vector<std::string> MppiOptions::validate() const {
  std::vector<std::string> p;
  check_range(p, "samples", samples, 2, kMaxSamples);
  check_range(p, "horizon", horizon, 1, kMaxHorizon);
  check_range(p, "iterations", iterations, 1, kMaxIterations);
  check_range(p, "knot_steps", knot_steps, 1, kMaxHorizon);
  if (!(sigma > 0) || !std::isfinite(sigma)) p.push_back("sigma must be > 0, got " + format_number(sigma));
  if (!(temperature > 0) || !std::isfinite(temperature))
    p.push_back("temperature must be > 0, got " + std::to_string(temperature));
  return p;
}

Result<Mppi> Mppi::create(const env::EnvOptions& env, const MppiOptions& options, Prior prior) {
  std::vector<std::string> p = options.validate();
  if (!p.empty()) {
    std::string m = "invalid MPPI options:";
    for (auto& s : p) m += " " + s + ";";
    return Error{m};
  }
  env::EnvOptions e = env;
  e.episode_steps = options.horizon + 1;  // a rollout is never truncated
  e.param_spread = 0;                     // the planner's model is the nominal one
  auto rollouts = env::BatchEnv::create(e, options.samples);
  if (!rollouts) return Error{rollouts.message()};
  return Mppi(std::move(*rollouts), options, std::move(prior));
}

Mppi::Mppi(env::BatchEnv rollouts, const MppiOptions& o, Prior prior)
    : env_(std::move(rollouts)), o_(o), prior_(std::move(prior)), rng_(o.seed) {
  reset();
  inputs_.assign(static_cast<std::size_t>(o_.samples) * o_.horizon, 0.0);
  scores_.assign(o_.samples, 0.0);
  weights_.assign(o_.samples, 0.0);
  base_.assign(o_.samples, 0.0f);
  actions_.assign(o_.samples, 0.0f);
  alive_.assign(o_.samples, 1);
  locked_.assign(o_.samples, 0);
  knots_.assign(static_cast<std::size_t>(o_.horizon / o_.knot_steps + 2), 0.0);
}

void Mppi::reset() { plan_.assign(o_.horizon, 0.0); }

double Mppi::act(const model::State& x, model::Equilibrium target, double base, bool locked, double held) {
  locked = locked && prior_;
  held_ = held;
  if (!locked)
    for (int i = 0; i < o_.iterations; ++i) iterate(x, target);
  const double a = locked ? base : std::clamp((prior_ ? base : 0.0) + plan_[0], -1.0, 1.0);
  std::rotate(plan_.begin(), plan_.begin() + 1, plan_.end());
  if (plan_.size() > 1) plan_.back() = plan_[plan_.size() - 2];
  return a;
}

void Mppi::iterate(const model::State& x0, model::Equilibrium target) {
  const int K = o_.samples, H = o_.horizon, S = o_.knot_steps;
  // Sample k's inputs: the plan plus noise interpolated between knots (0: the plan, 1: zero).
  for (int k = 0; k < K; ++k) {
    double* in = &inputs_[static_cast<std::size_t>(k) * H];
    if (k <= 1) {
      if (k == 0) std::copy(plan_.begin(), plan_.end(), in);
      else std::fill(in, in + H, 0.0);
      continue;
    }
    for (double& v : knots_) v = o_.sigma * rng_.normal();
    for (int t = 0; t < H; ++t) {
      const double f = static_cast<double>(t % S) / S;
      in[t] = plan_[t] + (1 - f) * knots_[t / S] + f * knots_[t / S + 1];
    }
  }
  for (int k = 0; k < K; ++k) env_.reset_to(k, x0, target), env_.set_held_action(k, held_);
  std::fill(scores_.begin(), scores_.end(), 0.0);
  std::fill(alive_.begin(), alive_.end(), 1);
  for (int t = 0; t < H; ++t) {
    if (prior_) prior_(env_, t == 0, base_.data(), locked_.data());
    for (int k = 0; k < K; ++k) {
      const double r = locked_[k] ? 0.0 : inputs_[static_cast<std::size_t>(k) * H + t];
      const double a = std::clamp(base_[k] + r, -1.0, 1.0);
      actions_[k] = static_cast<float>(a);
      inputs_[static_cast<std::size_t>(k) * H + t] = a - base_[k];  // what was applied, as residual
    }
    env_.step(actions_.data(), out_);
    for (int k = 0; k < K; ++k) {
      if (!alive_[k]) continue;
      if (out_.end[k] == env::EndReason::kNonFinite) {
        alive_[k] = 0;  // the environment restarted it; its score stops here
        continue;
      }
      scores_[k] += out_.reward[k];  // a violated limit's step earns the termination reward
      if (out_.end[k] == env::EndReason::kTerminated) alive_[k] = 0;
    }
  }
  // Softmax weights with a temperature in units of the scores' spread.
  double best = scores_[0], mean = 0;
  for (double s : scores_) best = std::max(best, s), mean += s;
  mean /= K;
  double var = 0;
  for (double s : scores_) var += (s - mean) * (s - mean);
  const double lambda = std::max(1e-9, o_.temperature * std::sqrt(var / K));
  double wsum = 0;
  for (int k = 0; k < K; ++k) wsum += (weights_[k] = std::exp((scores_[k] - best) / lambda));
  for (int t = 0; t < H; ++t) {
    double v = 0;
    for (int k = 0; k < K; ++k) v += weights_[k] * inputs_[static_cast<std::size_t>(k) * H + t];
    plan_[t] = v / wsum;
  }
  best_ = best, mean_ = mean;
}

}  // namespace rdip::mpc
