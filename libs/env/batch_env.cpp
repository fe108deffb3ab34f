#include "env/batch_env.h"
#include "env/observation.h"

#include <algorithm>
#include <cmath>

#include "env/reward.h"
#include "model/fast_trig.h"

namespace rdip::env {

using model::Equilibrium;
using model::State;

Result<BatchEnv> BatchEnv::create(const EnvOptions& options, int num_envs) {
  if (auto problems = options.validate(); !problems.empty())
    return Error{"environment options: " + model::join_problems(problems)};
  if (num_envs < 1) return Error{"num_envs must be >= 1, got " + std::to_string(num_envs)};
  return BatchEnv(options, num_envs);
}

BatchEnv::BatchEnv(const EnvOptions& options, int num_envs)
    : options_(options),
      h_(model::coefficients(options.params)),
      n_(num_envs),
      obs_size_(observation_size(options.ep_encoding)),
      x_(static_cast<std::size_t>(num_envs)),
      u_(num_envs, 0.0),
      target_(num_envs, Equilibrium::kDownDown),
      t_(num_envs, 0),
      return_(num_envs, 0.0),
      obs_(static_cast<std::size_t>(num_envs) * obs_size_, 0.0f) {
  rng_.reserve(num_envs);
  for (int k = 0; k < num_envs; ++k) rng_.emplace_back(options.seed + static_cast<std::uint64_t>(k));
  reset_all();
}

void BatchEnv::reset_all() {
  for (int i = 0; i < n_; ++i) reset(i);
}

void BatchEnv::reset(int i) {
  Rng& r = rng_[i];
  const StartDistribution& s = options_.start;
  auto pick_target = [&] {
    return options_.fixed_target >= 0 ? static_cast<Equilibrium>(options_.fixed_target)
                                      : static_cast<Equilibrium>(r.below(4));
  };
  auto near = [&](Equilibrium e, double a, double v) {
    State x = model::equilibrium_state(e);
    x.theta += r.uniform(-a, a), x.alpha += r.uniform(-a, a), x.beta += r.uniform(-a, a);
    x.dtheta += r.uniform(-v, v), x.dalpha += r.uniform(-v, v), x.dbeta += r.uniform(-v, v);
    return x;
  };
  // No draw at all when an option is off, so runs without them are as before.
  const double pick = s.at_equilibrium > 0 || s.at_target > 0 ? r.uniform(0.0, 1.0) : 1.0;
  if (pick < s.at_target) {
    const Equilibrium ep = pick_target();
    reset_to(i, near(ep, s.target_angle, s.target_rate), ep);
    return;
  }
  if (pick < s.at_target + s.at_equilibrium) {
    const State x = near(static_cast<Equilibrium>(r.below(4)), s.near_angle, s.near_rate);
    reset_to(i, x, pick_target());
    return;
  }
  // Eq. (15)
  const State x{r.uniform(-s.theta, s.theta),   r.uniform(-s.alpha, s.alpha),
                r.uniform(-s.beta, s.beta),     r.uniform(-s.dtheta, s.dtheta),
                r.uniform(-s.dalpha, s.dalpha), r.uniform(-s.dbeta, s.dbeta)};
  reset_to(i, x, pick_target());
}

void BatchEnv::reset_to(int i, const State& x, Equilibrium target) {
  x_.set(static_cast<std::size_t>(i), x);
  target_[i] = target;
  t_[i] = 0;
  return_[i] = 0.0;
  write_observation(i, obs_.data() + static_cast<std::size_t>(i) * obs_size_);
}

// Eq. (13), through the function the controller shares (observation.h).
void BatchEnv::write_observation(int i, float* o) const {
  const std::size_t k = static_cast<std::size_t>(i);
  const model::State x{x_.theta[k], x_.alpha[k], x_.beta[k], x_.dtheta[k], x_.dalpha[k], x_.dbeta[k]};
  env::write_observation<model::FastTrig>(x, static_cast<int>(target_[i]), options_.ep_encoding,
                                          options_.rate_scale, o);
}

void BatchEnv::step(const float* actions, StepOutput& out) {
  const std::size_t n = static_cast<std::size_t>(n_);
  out.next_obs.resize(n * obs_size_);
  out.reward.resize(n);
  out.end.resize(n);
  out.episode_return.resize(n);
  out.episode_length.resize(n);

  for (std::size_t i = 0; i < n; ++i) {
    // A NaN action stays NaN (and is caught below as a non-finite state).
    const double a = std::isnan(actions[i]) ? actions[i] : std::clamp(actions[i], -1.0f, 1.0f);
    u_[i] = a * options_.u_max;
  }
  if (options_.reference_kernel)
    model::rk4_steps_reference(h_, x_, u_.data(), options_.substeps, options_.dt);
  else
    model::rk4_steps(h_, x_, u_.data(), options_.substeps, options_.dt);

  const Limits& lim = options_.limits;
  for (std::size_t i = 0; i < n; ++i) {
    const State x = x_.get(i);
    float* next = out.next_obs.data() + i * obs_size_;
    ++t_[i];
    ++stats_.agent_steps;
    EndReason end = EndReason::kNone;
    double r = 0.0;
    const bool finite = std::isfinite(x.theta) && std::isfinite(x.alpha) && std::isfinite(x.beta) &&
                        std::isfinite(x.dtheta) && std::isfinite(x.dalpha) && std::isfinite(x.dbeta);
    if (!finite) {
      end = EndReason::kNonFinite;
      std::fill(next, next + obs_size_, 0.0f);
      ++stats_.nonfinite_resets;
    } else {
      write_observation(static_cast<int>(i), next);
      const bool violated =
          (lim.max_arm_speed > 0 && std::abs(x.dtheta) > lim.max_arm_speed) ||
          (lim.max_arm_angle > 0 && std::abs(x.theta) > lim.max_arm_angle) ||
          (lim.max_pendulum_speed > 0 &&
           (std::abs(x.dalpha) > lim.max_pendulum_speed || std::abs(x.dbeta) > lim.max_pendulum_speed));
      if (violated) {
        end = EndReason::kTerminated;
        r = options_.termination_reward;
        ++stats_.terminations;
      } else {
        r = reward(x, u_[i], target_[i], options_.reward);
        if (t_[i] >= options_.episode_steps) {
          end = EndReason::kTruncated;
          ++stats_.truncations;
        }
      }
    }
    return_[i] += r;
    out.reward[i] = static_cast<float>(r);
    out.end[i] = end;
    out.episode_return[i] = end == EndReason::kNone ? 0.0f : static_cast<float>(return_[i]);
    out.episode_length[i] = end == EndReason::kNone ? 0 : t_[i];
    if (end != EndReason::kNone) {
      ++stats_.episodes;
      reset(static_cast<int>(i));
    } else {
      std::copy(next, next + obs_size_, obs_.data() + i * obs_size_);
    }
  }
}

void BatchEnv::save(BinaryWriter& w) const {
  w.put<std::int32_t>(n_);
  w.put<std::int32_t>(obs_size_);
  for (const auto* v : {&x_.theta, &x_.alpha, &x_.beta, &x_.dtheta, &x_.dalpha, &x_.dbeta}) w.put_vector(*v);
  w.put_vector(u_);
  w.put_vector(target_);
  w.put_vector(t_);
  w.put_vector(return_);
  for (const Rng& r : rng_) w.put(r.state());
  w.put_vector(obs_);
  w.put(stats_);
}

Status BatchEnv::load(BinaryReader& r) {
  std::int32_t n = 0, obs_size = 0;
  Status s = r.get(n);
  if (s) s = r.get(obs_size);
  if (!s) return s;
  if (n != n_ || obs_size != obs_size_)
    return Error{r.source() + ": environment snapshot of " + std::to_string(n) + " instances with observations of " +
                 std::to_string(obs_size) + " does not fit " + std::to_string(n_) + " instances of " +
                 std::to_string(obs_size_)};
  BatchEnv tmp = *this;  // loaded in full before anything here changes
  const std::size_t N = static_cast<std::size_t>(n);
  for (auto* v : {&tmp.x_.theta, &tmp.x_.alpha, &tmp.x_.beta, &tmp.x_.dtheta, &tmp.x_.dalpha, &tmp.x_.dbeta})
    if (s) s = r.get_array(v->data(), N);
  if (s) s = r.get_array(tmp.u_.data(), N);
  if (s) s = r.get_array(tmp.target_.data(), N);
  if (s) s = r.get_array(tmp.t_.data(), N);
  if (s) s = r.get_array(tmp.return_.data(), N);
  for (Rng& g : tmp.rng_) {
    Rng::State st{};
    if (s) s = r.get(st);
    g.set_state(st);
  }
  if (s) s = r.get_array(tmp.obs_.data(), tmp.obs_.size());
  if (s) s = r.get(tmp.stats_);
  if (!s) return s;
  *this = std::move(tmp);
  return Status::Ok();
}

}  // namespace rdip::env
