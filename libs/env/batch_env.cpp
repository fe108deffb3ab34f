#include "env/batch_env.h"

#include <algorithm>
#include <cmath>

#include "core/constants.h"
#include "env/reward.h"
#include "model/fast_trig.h"
#include "policy/observation.h"

namespace rdip::env {

using model::Equilibrium;
using model::State;

namespace {

// The angle the rig reports at `angle`: the count of an ideal encoder, back in radians, as the
// bridge converts it. Non-finite angles (caught by step()) and angles past the int32 count range
// (over 10^5 turns) pass through unchanged rather than overflow the count.
double encoder_angle(double angle, int per_rev) {
  if (!(std::abs(angle) * per_rev < 2e9 * kTwoPi)) return angle;
  return rig::counts_to_angle(rig::angle_to_counts(angle, per_rev), per_rev);
}

// The three encoder axes: an angle, its rate and its counts per revolution (0: exact).
struct Axis {
  double State::*angle;
  double State::*rate;
  int Encoders::*counts;
};
constexpr Axis kAxes[3] = {{&State::theta, &State::dtheta, &Encoders::counts_theta},
                           {&State::alpha, &State::dalpha, &Encoders::counts_alpha},
                           {&State::beta, &State::dbeta, &Encoders::counts_beta}};

std::int64_t nanoseconds(double seconds) { return static_cast<std::int64_t>(std::llround(seconds * 1e9)); }

}  // namespace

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
      obs_size_(policy::observation_size(options.ep_encoding)),
      x_(static_cast<std::size_t>(num_envs)),
      u_(num_envs, 0.0),
      target_(num_envs, Equilibrium::kDownDown),
      t_(num_envs, 0),
      return_(num_envs, 0.0),
      obs_(static_cast<std::size_t>(num_envs) * obs_size_, 0.0f) {
  rng_.reserve(num_envs);
  for (int k = 0; k < num_envs; ++k) rng_.emplace_back(options.seed + static_cast<std::uint64_t>(k));
  const std::size_t n = static_cast<std::size_t>(num_envs);
  if (options.spreads()) {
    params_.assign(n, options.params);
    hb_.resize(n);
    hb_.printed_d2 = h_.printed_d2;
  }
  if (options.latency_steps > 0) u_next_.assign(n, 0.0);
  if (options.encoders.on()) {
    const rig::RateEstimator est(options.encoders.rate_window);
    measured_.assign(n, State{});
    samples_.assign(n, 0);
    rate_.assign(n, {est, est, est});
    if (options.encoders.rates == RateEstimate::kObserver)
      observer_.assign(n, estimation::StateObserver(h_, observer_config(options.encoders)));
    if (options.encoders.rates == RateEstimate::kCompensated)
      compensated_.assign(n, estimation::CompensatedDifference(h_, options.encoders.rate_window));
    if (options.encoders.rates != RateEstimate::kDifference) predicted_.resize(n);
  }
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

void BatchEnv::set_held_action(int i, double a) { u_[i] = std::clamp(a, -1.0, 1.0) * options_.u_max; }

void BatchEnv::reset_to(int i, const State& x, Equilibrium target) {
  x_.set(static_cast<std::size_t>(i), x);
  target_[i] = target;
  t_[i] = 0;
  return_[i] = 0.0;
  u_[i] = 0.0;  // a new episode starts with the motor idle (held over the first latency_steps)
  if (!params_.empty()) draw_params(i);
  if (!measured_.empty()) prime_encoders(i);
  write_observation(i, obs_.data() + static_cast<std::size_t>(i) * obs_size_);
}

void BatchEnv::set_state(int i, const State& x) {
  x_.set(static_cast<std::size_t>(i), x);
  if (!measured_.empty()) sense(i, false);
  write_observation(i, obs_.data() + static_cast<std::size_t>(i) * obs_size_);
}

State BatchEnv::measured(int i) const { return measured_.empty() ? state(i) : measured_[i]; }

const model::Params& BatchEnv::params(int i) const { return params_.empty() ? options_.params : params_[i]; }

// Each physical parameter times its own U(1 - s, 1 + s); g is a constant of nature, not an
// identified value. A draw that model::validate rejects (the pendulums' mass matrix singular,
// possible only for large s) is drawn again; after 100 such draws the nominal parameters stand.
void BatchEnv::draw_params(int i) {
  const auto& fields = model::param_fields();
  model::Params p = options_.params;
  for (int attempt = 0; attempt < 100; ++attempt) {
    model::Params q = options_.params;
    for (std::size_t k = 0; k < fields.size(); ++k) {
      const double s = std::max(options_.param_spread, options_.field_spread[k]);
      if (fields[k].kind != model::FieldKind::kGravity) q.*fields[k].member *= rng_[i].uniform(1.0 - s, 1.0 + s);
    }
    if (model::validate(q).empty()) {
      p = q;
      break;
    }
  }
  params_[i] = p;
  hb_.set(static_cast<std::size_t>(i), model::coefficients(p));
}

// The estimator's window is filled with the samples the start state would have given over the
// last rate_window ms moving at its own rates: a start is seen as on a running rig.
void BatchEnv::prime_encoders(int i) {
  const Encoders& e = options_.encoders;
  const State x = state(i);
  State m = x;
  for (int j = 0; j < 3; ++j) {
    const Axis& a = kAxes[j];
    const int counts = e.*a.counts;
    if (counts <= 0) continue;
    rig::RateEstimator& est = rate_[i][j];
    est.reset();
    for (int k = -e.rate_window; k <= 0; ++k)
      m.*a.rate = est.add(k * nanoseconds(options_.dt), encoder_angle(x.*a.angle + x.*a.rate * (k * options_.dt), counts));
    m.*a.angle = encoder_angle(x.*a.angle, counts);
  }
  samples_[i] = 0;
  measured_[i] = m;
  if (!observer_.empty()) observer_[i].reset(m);
  if (!compensated_.empty()) compensated_[i].reset(m);
}

// The model-based estimates' predictions of the next sample under u, every instance's at once
// through the physics' SIMD kernel (the estimates' own scalar prediction, to its rounding).
void BatchEnv::predict_estimates(const double* u) {
  if (predicted_.size() == 0) return;
  for (int i = 0; i < n_; ++i)
    predicted_.set(static_cast<std::size_t>(i), !observer_.empty() ? observer_[i].state() : compensated_[i].state());
  const int k = !observer_.empty() ? observer_[0].substeps(options_.dt) : 1;
  if (options_.reference_kernel)
    model::rk4_steps_reference(h_, predicted_, u, k, options_.dt / k);
  else
    model::rk4_steps(h_, predicted_, u, k, options_.dt / k);
}

// One encoder reading of instance i's state, as the bridge makes it every 1 ms, after a physics
// step under u; without a new sample (set_state) the estimated rates stay as they were. A
// model-based estimate gives the quantised axes' rates; their angles stay the encoders', as the
// bridge publishes them.
void BatchEnv::sense(int i, bool new_sample, double u) {
  const State x = state(i);
  State& m = measured_[i];
  const std::int64_t t = new_sample ? ++samples_[i] * nanoseconds(options_.dt) : 0;
  State y = x;  // the encoders' angles
  for (int j = 0; j < 3; ++j) {
    const Axis& a = kAxes[j];
    const int counts = options_.encoders.*a.counts;
    if (counts <= 0) {
      m.*a.angle = x.*a.angle, m.*a.rate = x.*a.rate;
      continue;
    }
    m.*a.angle = y.*a.angle = encoder_angle(x.*a.angle, counts);
    if (new_sample && options_.encoders.rates == RateEstimate::kDifference) m.*a.rate = rate_[i][j].add(t, m.*a.angle);
  }
  if (!new_sample || options_.encoders.rates == RateEstimate::kDifference) return;
  const State p = predicted_.get(static_cast<std::size_t>(i));
  const State& e = !observer_.empty() ? observer_[i].correct(options_.dt, p, y.theta, y.alpha, y.beta)
                                      : compensated_[i].update(options_.dt, u, p, y.theta, y.alpha, y.beta);
  for (int j = 0; j < 3; ++j) {
    const Axis& a = kAxes[j];
    if (options_.encoders.*a.counts > 0) m.*a.rate = e.*a.rate;
  }
}

// Eq. (13), through the function the controller shares (policy/observation.h).
void BatchEnv::write_observation(int i, float* o) const {
  const std::size_t k = static_cast<std::size_t>(i);
  const model::State x = measured_.empty()
                             ? model::State{x_.theta[k], x_.alpha[k], x_.beta[k], x_.dtheta[k], x_.dalpha[k], x_.dbeta[k]}
                             : measured_[k];
  policy::write_observation<model::FastTrig>(x, static_cast<int>(target_[i]), options_.ep_encoding,
                                             options_.rate_scale, o);
}

// `steps` physics steps with u held; with encoders, one at a time, each followed by a reading.
void BatchEnv::advance(const double* u, int steps) {
  auto integrate = [&](int k) {
    if (params_.empty()) {
      if (options_.reference_kernel)
        model::rk4_steps_reference(h_, x_, u, k, options_.dt);
      else
        model::rk4_steps(h_, x_, u, k, options_.dt);
    } else {
      if (options_.reference_kernel)
        model::rk4_steps_reference(hb_, x_, u, k, options_.dt);
      else
        model::rk4_steps(hb_, x_, u, k, options_.dt);
    }
  };
  if (measured_.empty()) {
    integrate(steps);
    return;
  }
  for (int s = 0; s < steps; ++s) {
    integrate(1);
    predict_estimates(u);
    for (int i = 0; i < n_; ++i) sense(i, true, u[i]);
  }
}

void BatchEnv::step(const float* actions, StepOutput& out) {
  const std::size_t n = static_cast<std::size_t>(n_);
  out.next_obs.resize(n * obs_size_);
  out.reward.resize(n);
  out.end.resize(n);
  out.episode_return.resize(n);
  out.episode_length.resize(n);

  // With latency the new actions wait in u_next_ while u_ is held for latency_steps.
  const int delay = options_.latency_steps;
  double* u_new = delay > 0 ? u_next_.data() : u_.data();
  for (std::size_t i = 0; i < n; ++i) {
    // A NaN action stays NaN (and is caught below as a non-finite state).
    const double a = std::isnan(actions[i]) ? actions[i] : std::clamp(actions[i], -1.0f, 1.0f);
    u_new[i] = a * options_.u_max;
  }
  if (delay > 0) {
    advance(u_.data(), delay);
    u_.swap(u_next_);
  }
  advance(u_.data(), options_.substeps - delay);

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
  // Only with the options that need them, so a default snapshot is as before.
  if (!params_.empty()) w.put_vector(params_);
  if (!measured_.empty()) {
    w.put_vector(measured_);
    w.put_vector(samples_);
    w.put_vector(rate_);
  }
  // A model-based rate estimate: its kind, then what each instance's remembers (not its model or
  // gains, which are the options').
  if (options_.encoders.on() && options_.encoders.rates != RateEstimate::kDifference) {
    w.put<std::int32_t>(static_cast<std::int32_t>(options_.encoders.rates));
    for (const estimation::StateObserver& o : observer_) {
      w.put(o.state());
      if (o.config().adaptive()) w.put(o.fast_left());
    }
    for (const estimation::CompensatedDifference& c : compensated_) w.put(c.memory());
  }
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
  if (s && !tmp.params_.empty()) {
    s = r.get_array(tmp.params_.data(), N);
    for (std::size_t i = 0; s && i < N; ++i) tmp.hb_.set(i, model::coefficients(tmp.params_[i]));
  }
  if (s && !tmp.measured_.empty()) s = r.get_array(tmp.measured_.data(), N);
  if (s && !tmp.samples_.empty()) s = r.get_array(tmp.samples_.data(), N);
  if (s && !tmp.rate_.empty()) s = r.get_array(tmp.rate_.data(), N);
  if (s && options_.encoders.on() && options_.encoders.rates != RateEstimate::kDifference) {
    std::int32_t kind = -1;
    s = r.get(kind);
    if (s && kind != static_cast<std::int32_t>(options_.encoders.rates))
      return Error{r.source() + ": environment snapshot of rate estimate " + std::to_string(kind) + " does not fit " +
                   rate_estimate_name(options_.encoders.rates)};
    for (estimation::StateObserver& o : tmp.observer_) {
      State x;
      double fast_left = 0;
      if (s) s = r.get(x);
      if (s && o.config().adaptive()) s = r.get(fast_left);
      o.reset(x, fast_left);
    }
    for (estimation::CompensatedDifference& c : tmp.compensated_) {
      estimation::CompensatedDifference::Memory m;
      if (s) s = r.get(m);
      c.restore(m);
    }
  }
  if (!s) return s;
  *this = std::move(tmp);
  return Status::Ok();
}

}  // namespace rdip::env
