#include "apg/shac.h"

#include <algorithm>
#include <cmath>

#include "apg/step_gradient.h"
#include "control/policy_controller.h"
#include "env/batch_env.h"
#include "nn/polyak.h"
#include "nn/serialize.h"

namespace rdip::apg {

using detail::Mat6;
using detail::Vec6;

std::vector<std::string> ShacOptions::validate() const {
  std::vector<std::string> p = env.validate();
  if (envs < 1) p.push_back("envs must be >= 1");
  if (window < 1) p.push_back("window must be >= 1");
  if (episode_steps < 1) p.push_back("episode_steps must be >= 1");
  if (!(gamma > 0 && gamma <= 1)) p.push_back("gamma must be in (0, 1]");
  if (!(lambda >= 0 && lambda <= 1)) p.push_back("lambda must be in [0, 1]");
  if (!(actor_lr >= 0) || !(critic_lr > 0)) p.push_back("actor_lr must be >= 0 and critic_lr > 0");
  if (!(actor_grad_clip >= 0)) p.push_back("actor_grad_clip must be >= 0 (0: off)");
  if (critic_steps < 0 || critic_batch < 1) p.push_back("critic_steps must be >= 0 and critic_batch >= 1");
  if (!(target_tau > 0 && target_tau <= 1)) p.push_back("target_tau must be in (0, 1]");
  for (std::string& q : detail::undifferentiable(env)) p.push_back(std::move(q));
  return p;
}

// The forward pass's record of one window, kept for the backward pass and the critic's targets:
// W actor workspaces (the activations of each step), the observations and states of steps
// 0..W, the actions, the model's and the reward's derivatives; and the critic's workspace.
struct Shac::Window {
  Window(const nn::MlpShape& actor, const nn::MlpShape& critic, int envs, int window, int critic_batch)
      : cws(critic, std::max(envs, critic_batch)),
        obs(static_cast<std::size_t>(window + 1) * envs * actor.input, 0.0f),
        action(static_cast<std::size_t>(window) * envs),
        x(static_cast<std::size_t>(window + 1) * envs),
        jx(static_cast<std::size_t>(window) * envs),
        ju(jx.size()),
        rx(jx.size()),
        ru(jx.size()),
        r(jx.size(), 0.0) {
    ws.reserve(static_cast<std::size_t>(window));
    for (int t = 0; t < window; ++t) ws.emplace_back(actor, envs);
  }
  std::vector<nn::MlpWorkspace<float>> ws;
  nn::MlpWorkspace<float> cws;
  std::vector<float> obs, action;
  std::vector<model::State> x;
  std::vector<Mat6> jx;
  std::vector<Vec6> ju, rx;
  std::vector<double> ru, r;
};

Shac::Shac(Shac&&) noexcept = default;
Shac& Shac::operator=(Shac&&) noexcept = default;
Shac::~Shac() = default;

Shac::Shac(const policy::Policy& start, const ShacOptions& o)
    : o_(o),
      policy_(std::make_unique<policy::Policy>(start)),
      critic_(nn::MlpShape{start.obs_size(), o.critic_hidden, 1}, o.critic_batch),
      target_(critic_),
      actor_adam_(start.mlp().num_params()),
      critic_adam_(critic_.num_params()),
      x_(static_cast<std::size_t>(o.envs)),
      goal_(static_cast<std::size_t>(o.envs)),
      h_(static_cast<std::size_t>(o.envs)),
      draw_of_(static_cast<std::size_t>(o.envs), 0),
      steps_(static_cast<std::size_t>(o.envs), 0),
      returns_(static_cast<std::size_t>(o.envs), 0.0),
      rng_(o.seed),
      w_(std::make_unique<Window>(start.mlp().shape(), critic_.shape(), o.envs, o.window, o.critic_batch)) {
  critic_.init_pytorch_default(rng_);
  target_ = critic_;
  // The first episodes are cut short at random, so that the episodes' phases stay spread (the
  // windows and the critic's data mix starts, swings and holds).
  for (int i = 0; i < o_.envs; ++i) {
    const auto k = static_cast<std::size_t>(i);
    x_[k] = draw_start(i, goal_[k]);
    steps_[k] = static_cast<int>(rng_.below(static_cast<std::uint64_t>(o_.episode_steps)));
  }
}

Result<Shac> Shac::create(const policy::Policy& start, const ShacOptions& options) {
  ShacOptions o = options;
  o.env.ep_encoding = start.info().ep_encoding;
  o.env.rate_scale = start.info().rate_scale;
  if (auto p = o.validate(); !p.empty()) return Error{"shac: " + join_problems(p)};
  if (start.obs_size() != policy::observation_size(o.env.ep_encoding) || start.act_size() != 1)
    return Error{"shac: the policy has " + std::to_string(start.obs_size()) + " inputs and " +
                 std::to_string(start.act_size()) + " outputs; its encoding needs " +
                 std::to_string(policy::observation_size(o.env.ep_encoding)) + " and 1"};
  return Shac(start, o);
}

model::State Shac::draw_start(int i, model::Equilibrium& target) {
  draw_of_[static_cast<std::size_t>(i)] = draws_;
  return redraw(i, draws_++, target);
}

model::State Shac::redraw(int i, std::uint64_t draw, model::Equilibrium& target) {
  env::EnvOptions e = o_.env;
  e.seed = o_.seed * 0x9E3779B97F4A7C15ULL + 1 + draw;
  auto one = env::BatchEnv::create(e, 1);  // validated options: cannot fail
  target = one->target(0);
  h_[static_cast<std::size_t>(i)] = model::coefficients(one->params(0));  // the episode's own, with param_spread
  return one->state(0);
}

Result<ShacIteration> Shac::step(bool train_actor) {
  const int N = o_.envs, W = o_.window, obs_n = policy_->obs_size();
  const env::EnvOptions& e = o_.env;
  const auto at = [N](int t, int i) { return static_cast<std::size_t>(t) * N + i; };
  nn::Mlp<float>& net = policy_->mlp();
  // Columns of episodes that ended earlier keep stale values: their outputs are never read and
  // their gradients are zero.
  Window& b = *w_;
  auto& ws = b.ws;
  auto& cws = b.cws;
  auto& obs = b.obs;
  auto& action = b.action;
  auto& x = b.x;
  auto& jx = b.jx;
  auto& ju = b.ju;
  auto& rx = b.rx;
  auto& ru = b.ru;
  auto& r = b.r;
  std::vector<int> end(static_cast<std::size_t>(N), W);      // steps 0..end-1 are live
  std::vector<char> bootstrap(static_cast<std::size_t>(N), 1);  // V at x_end (not after a limit)
  std::vector<char> ended(static_cast<std::size_t>(N), 0);      // the episode is over
  auto write_obs = [&](int t, int i) {
    policy::write_observation<model::StdTrig>(x[at(t, i)], static_cast<int>(goal_[i]), e.ep_encoding, e.rate_scale,
                                           obs.data() + at(t, i) * obs_n);
  };
  auto obs_at = [&](int t) { return nn::ConstMatrixMap<float>(obs.data() + at(t, 0) * obs_n, obs_n, N); };

  // The window, forward.
  for (int i = 0; i < N; ++i) x[at(0, i)] = x_[i];
  for (int t = 0; t < W; ++t) {
    for (int i = 0; i < N; ++i)
      if (t < end[i]) write_obs(t, i);
    const auto y = net.forward(obs_at(t), ws[static_cast<std::size_t>(t)]);
    for (int i = 0; i < N; ++i) {
      if (t >= end[i]) continue;
      model::State next;
      double u;
      if (!detail::forward_step(h_[i], e, x[at(t, i)], y(0, i), action[at(t, i)], u, next, jx[at(t, i)], ju[at(t, i)])) {
        end[i] = t, bootstrap[i] = 0, ended[i] = 1;
        r[at(t, i)] = e.termination_reward;
        continue;
      }
      x[at(t + 1, i)] = next;
      r[at(t, i)] = detail::reward_with_gradient(next, u, goal_[i], rx[at(t, i)], ru[at(t, i)]);
      if (steps_[i] + t + 1 >= o_.episode_steps) end[i] = t + 1, ended[i] = 1;  // truncated: V still stands
    }
  }
  for (int i = 0; i < N; ++i)
    if (bootstrap[i]) write_obs(end[i], i);

  // V and dV/dx at each window's end (the current critic).
  std::vector<float> ends(static_cast<std::size_t>(N) * obs_n, 0.0f);
  for (int i = 0; i < N; ++i)
    if (bootstrap[i]) std::copy_n(obs.data() + at(end[i], i) * obs_n, obs_n, ends.data() + static_cast<std::size_t>(i) * obs_n);
  const auto v_end = critic_.forward(nn::ConstMatrixMap<float>(ends.data(), obs_n, N), cws);
  std::vector<double> v_end_d(static_cast<std::size_t>(N));
  for (int i = 0; i < N; ++i) v_end_d[i] = v_end(0, i);
  std::vector<float> ones(static_cast<std::size_t>(N), 1.0f);
  const auto dv = critic_.backward(nn::ConstMatrixMap<float>(ones.data(), 1, N), cws, nn::ParamGrad::kSkip,
                                   nn::InputGrad::kCompute);
  std::vector<Vec6> adj(static_cast<std::size_t>(N), Vec6::Zero());
  ShacIteration it;
  for (int i = 0; i < N; ++i) {
    double j = 0, discount = 1;
    for (int t = 0; t < end[i]; ++t, discount *= o_.gamma) j += discount * r[at(t, i)];
    if (bootstrap[i]) {
      j += discount * v_end_d[i];
      Vec6 g = Vec6::Zero();
      detail::add_observation_adjoint(x[at(end[i], i)], dv, i, e.rate_scale, g);
      adj[i] = discount * g;
    }
    it.window_objective += j / N;
  }

  // The window, backward: the actor's gradient of J.
  net.zero_grads();
  std::vector<float> dy(static_cast<std::size_t>(N));
  for (int t = W - 1; t >= 0; --t) {
    const double discount = std::pow(o_.gamma, t);
    for (int i = 0; i < N; ++i) {
      if (t >= end[i]) {
        dy[i] = 0.0f;
        continue;
      }
      dy[i] = static_cast<float>(detail::backward_step(adj[i], rx[at(t, i)], ru[at(t, i)], jx[at(t, i)], ju[at(t, i)],
                                                        action[at(t, i)], e.u_max, discount));
    }
    const auto dobs = net.backward(nn::ConstMatrixMap<float>(dy.data(), 1, N), ws[static_cast<std::size_t>(t)],
                                   nn::ParamGrad::kAccumulate, nn::InputGrad::kCompute);
    for (int i = 0; i < N; ++i)
      if (t < end[i]) detail::add_observation_adjoint(x[at(t, i)], dobs, i, e.rate_scale, adj[i]);
  }
  net.grads() /= static_cast<float>(N);  // the mean over the episodes
  it.actor_grad_norm = static_cast<double>(net.grads().norm());
  if (train_actor && o_.actor_lr > 0) {
    nn::Vector<float> loss_grad = -net.grads();
    if (o_.actor_grad_clip > 0 && it.actor_grad_norm > o_.actor_grad_clip)
      loss_grad *= static_cast<float>(o_.actor_grad_clip / it.actor_grad_norm);
    nn::AdamOptions adam;
    adam.lr = o_.actor_lr;
    nn::adam_step<float>(adam, actor_adam_, net.params(), loss_grad);
  }

  // The critic: TD(lambda) targets on the target copy's values, then minibatch regression.
  std::vector<float> vt(static_cast<std::size_t>(W + 1) * N, 0.0f);
  for (int t = 0; t <= W; ++t) {
    const auto v = target_.forward(obs_at(t), cws);
    for (int i = 0; i < N; ++i) vt[at(t, i)] = v(0, i);
  }
  std::vector<float> sample_obs, sample_g;
  for (int i = 0; i < N; ++i) {
    double g = bootstrap[i] ? vt[at(end[i], i)] : 0.0;
    for (int t = end[i] - 1; t >= 0; --t) {
      const double next_v = t + 1 == end[i] ? g : vt[at(t + 1, i)];
      g = r[at(t, i)] + o_.gamma * ((1 - o_.lambda) * next_v + o_.lambda * g);
      sample_obs.insert(sample_obs.end(), obs.data() + at(t, i) * obs_n, obs.data() + at(t, i) * obs_n + obs_n);
      sample_g.push_back(static_cast<float>(g));
    }
    it.mean_value += vt[at(0, i)] / N;
  }
  const int samples = static_cast<int>(sample_g.size());
  if (samples > 0) {
    const int B = std::min(o_.critic_batch, samples);
    std::vector<float> bx(static_cast<std::size_t>(B) * obs_n), by(static_cast<std::size_t>(B)), bd(static_cast<std::size_t>(B));
    nn::AdamOptions adam;
    adam.lr = o_.critic_lr;
    for (int s = 0; s < o_.critic_steps; ++s) {
      for (int b = 0; b < B; ++b) {
        const auto k = static_cast<std::size_t>(rng_.below(static_cast<std::uint64_t>(samples)));
        std::copy_n(sample_obs.data() + k * obs_n, obs_n, bx.data() + static_cast<std::size_t>(b) * obs_n);
        by[b] = sample_g[k];
      }
      const auto v = critic_.forward(nn::ConstMatrixMap<float>(bx.data(), obs_n, B), cws);
      double loss = 0;
      for (int b = 0; b < B; ++b) {
        const double d = v(0, b) - by[b];
        loss += d * d / B;
        bd[b] = static_cast<float>(2 * d / B);
      }
      it.critic_loss += loss / o_.critic_steps;
      critic_.backward(nn::ConstMatrixMap<float>(bd.data(), 1, B), cws);
      nn::adam_step<float>(adam, critic_adam_, critic_.params(), critic_.grads());
    }
    nn::polyak_update<float>(target_.params(), critic_.params(), o_.target_tau);
  }

  // The episodes go on, or start afresh.
  for (int i = 0; i < N; ++i) {
    double sum = 0;
    for (int t = 0; t < end[i]; ++t) sum += r[at(t, i)];
    if (!ended[i]) {
      x_[i] = x[at(W, i)];
      steps_[i] += W;
      returns_[i] += sum;
      continue;
    }
    it.ended_return += returns_[i] + sum;
    ++it.episodes_ended;
    x_[i] = draw_start(i, goal_[i]);
    steps_[i] = 0;
    returns_[i] = 0;
  }
  if (it.episodes_ended) it.ended_return /= it.episodes_ended;
  it.iteration = ++iteration_;
  return it;
}

Status Shac::save(std::ostream& out) const {
  const auto n = static_cast<nn::Index>(o_.envs);
  const std::int64_t head[3] = {iteration_, static_cast<std::int64_t>(draws_), n};
  std::int64_t rng[4];
  for (int k = 0; k < 4; ++k) rng[k] = static_cast<std::int64_t>(rng_.state()[static_cast<std::size_t>(k)]);
  std::vector<double> x;
  std::vector<std::int64_t> goal, steps, draw_of;
  for (int i = 0; i < o_.envs; ++i) {
    const model::State& s = x_[static_cast<std::size_t>(i)];
    x.insert(x.end(), {s.theta, s.alpha, s.beta, s.dtheta, s.dalpha, s.dbeta});
    goal.push_back(static_cast<std::int64_t>(goal_[static_cast<std::size_t>(i)]));
    steps.push_back(steps_[static_cast<std::size_t>(i)]);
    draw_of.push_back(static_cast<std::int64_t>(draw_of_[static_cast<std::size_t>(i)]));
  }
  for (Status s : {nn::write_record<std::int64_t>(out, "shac.head", head, 3),
                   nn::write_record<std::int64_t>(out, "shac.rng", rng, 4),
                   policy_->mlp().save_params(out, "shac.actor"), critic_.save_params(out, "shac.critic"),
                   target_.save_params(out, "shac.target"), nn::save_adam_state(out, actor_adam_, "shac.actor_adam"),
                   nn::save_adam_state(out, critic_adam_, "shac.critic_adam"),
                   nn::write_record<double>(out, "shac.x", x.data(), 6 * n),
                   nn::write_record<std::int64_t>(out, "shac.goal", goal.data(), n),
                   nn::write_record<std::int64_t>(out, "shac.steps", steps.data(), n),
                   nn::write_record<double>(out, "shac.returns", returns_.data(), n),
                   nn::write_record<std::int64_t>(out, "shac.draw_of", draw_of.data(), n)})
    if (!s) return s;
  return Status::Ok();
}

Status Shac::load(std::istream& in) {
  const auto n = static_cast<nn::Index>(o_.envs);
  std::int64_t head[3], rng[4];
  if (Status s = nn::read_record<std::int64_t>(in, "shac.head", head, 3); !s) return s;
  if (head[2] != n)
    return Error{"shac.head: the state runs " + std::to_string(head[2]) + " episodes, the options " + std::to_string(n)};
  if (Status s = nn::read_record<std::int64_t>(in, "shac.rng", rng, 4); !s) return s;
  policy::Policy actor = *policy_;
  nn::Mlp<float> critic = critic_, target = target_;
  nn::AdamState<float> actor_adam(actor_adam_.size()), critic_adam(critic_adam_.size());
  std::vector<double> x(static_cast<std::size_t>(6 * n)), returns(static_cast<std::size_t>(n));
  std::vector<std::int64_t> goal(static_cast<std::size_t>(n)), steps(static_cast<std::size_t>(n)),
      draw_of(static_cast<std::size_t>(n));
  if (Status s = actor.mlp().load_params(in, "shac.actor"); !s) return s;
  if (Status s = critic.load_params(in, "shac.critic"); !s) return s;
  if (Status s = target.load_params(in, "shac.target"); !s) return s;
  if (Status s = nn::load_adam_state(in, actor_adam, "shac.actor_adam"); !s) return s;
  if (Status s = nn::load_adam_state(in, critic_adam, "shac.critic_adam"); !s) return s;
  if (Status s = nn::read_record<double>(in, "shac.x", x.data(), 6 * n); !s) return s;
  if (Status s = nn::read_record<std::int64_t>(in, "shac.goal", goal.data(), n); !s) return s;
  if (Status s = nn::read_record<std::int64_t>(in, "shac.steps", steps.data(), n); !s) return s;
  if (Status s = nn::read_record<double>(in, "shac.returns", returns.data(), n); !s) return s;
  if (Status s = nn::read_record<std::int64_t>(in, "shac.draw_of", draw_of.data(), n); !s) return s;
  *policy_ = std::move(actor);
  critic_ = std::move(critic), target_ = std::move(target);
  actor_adam_ = std::move(actor_adam), critic_adam_ = std::move(critic_adam);
  for (int i = 0; i < o_.envs; ++i) {
    const auto k = static_cast<std::size_t>(i);
    x_[k] = {x[6 * k], x[6 * k + 1], x[6 * k + 2], x[6 * k + 3], x[6 * k + 4], x[6 * k + 5]};
    goal_[k] = static_cast<model::Equilibrium>(goal[k]);
    steps_[k] = static_cast<int>(steps[k]);
    returns_[k] = returns[k];
    draw_of_[k] = static_cast<std::uint64_t>(draw_of[k]);
    model::Equilibrium unused;
    redraw(i, draw_of_[k], unused);  // the episode's parameters
  }
  Rng::State st;
  for (int k = 0; k < 4; ++k) st[static_cast<std::size_t>(k)] = static_cast<std::uint64_t>(rng[k]);
  rng_.set_state(st);
  iteration_ = static_cast<int>(head[0]);
  draws_ = static_cast<std::uint64_t>(head[1]);
  return Status::Ok();
}

}  // namespace rdip::apg
