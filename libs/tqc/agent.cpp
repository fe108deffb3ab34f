#include "tqc/agent.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/binary_io.h"
#include "nn/polyak.h"
#include "nn/serialize.h"
#include "tqc/bc.h"

namespace rdip::tqc {

namespace {

nn::MlpShape actor_shape(const TqcOptions& o) {
  return {o.obs_size, {o.actor_hidden.begin(), o.actor_hidden.end()}, 2 * o.act_size};
}
nn::MlpShape critic_shape(const TqcOptions& o) {
  return {o.obs_size + o.act_size, {o.critic_hidden.begin(), o.critic_hidden.end()}, o.n_quantiles};
}
nn::AdamOptions adam(float lr) {
  nn::AdamOptions a;
  a.lr = lr;
  return a;
}
nn::SquashedGaussianOptions head_options(const TqcOptions& o) {
  nn::SquashedGaussianOptions h;
  h.log_std_min = o.log_std_min;
  h.log_std_max = o.log_std_max;
  return h;
}

}  // namespace

Result<Agent> Agent::create(const TqcOptions& options) {
  if (auto problems = options.validate(); !problems.empty())
    return Error{"TQC options: " + join_problems(problems)};
  return Agent(options);
}

Agent::Agent(const TqcOptions& o)
    : o_(o),
      actor_adam_o_(adam(o.actor_lr)),
      critic_adam_o_(adam(o.critic_lr)),
      alpha_adam_o_(adam(o.alpha_lr)),
      actor_(actor_shape(o), o.batch_size),
      log_alpha_(std::log(o.initial_alpha)),
      alpha_adam_(1),
      rng_(o.seed),
      head_pi_(o.act_size, o.batch_size, head_options(o)),
      head_next_(o.act_size, o.batch_size, head_options(o)),
      head_act_(o.act_size, 1, head_options(o)),
      actor_ws_(actor_shape(o), o.batch_size),
      act_ws_(actor_shape(o), 1) {
  const nn::Index B = o.batch_size, A = o.act_size;
  // Initialisation order: actor, then each critic; targets start as copies (sb3).
  actor_.init_pytorch_default(rng_);
  actor_adam_ = nn::AdamState<float>(actor_.num_params());
  critics_.reserve(o.n_critics);
  for (int n = 0; n < o.n_critics; ++n) {
    critics_.emplace_back(critic_shape(o), o.batch_size);
    critics_.back().init_pytorch_default(rng_);
    critic_adam_.emplace_back(critics_.back().num_params());
  }
  targets_ = critics_;
  const auto N = static_cast<std::size_t>(o.n_critics);
  loss_.reserve(N);
  critic_ws_.reserve(N);
  for (std::size_t n = 0; n < N; ++n) {
    loss_.emplace_back(nn::QuantileHuberOptions{1, o.n_quantiles, false});
    critic_ws_.emplace_back(critic_shape(o), o.batch_size);
  }
  d_q_.assign(N, nn::Matrix<float>(o.n_quantiles, B));
  q_sum_.assign(N, nn::Matrix<float>(1, B));
  d_input_.assign(N, nn::Matrix<float>(A, B));
  abs_td_.assign(N, nn::Vector<float>(B));
  critic_loss_.assign(N, 0.0);
  noise_pi_.resize(A, B);
  noise_next_.resize(A, B);
  sa_.resize(o.obs_size + A, B);
  pooled_.resize(static_cast<nn::Index>(o.n_critics) * o.n_quantiles, B);
  target_atoms_.resize(o.target_atoms(), B);
  d_action_.resize(A, B);
  d_log_prob_.resize(1, B);
  d_head_bc_.resize(2 * A, B);
  bc_action_.resize(A, B);
  bc_grad_.resize(A, B);
  q_mean_.resize(1, B);
  log_alpha_grad_.resize(1);
}

void Agent::set_threads(int threads) {
  if (threads <= 1) {
    pool_.p.reset();
  } else if (this->threads() != threads) {
    pool_.p = std::make_unique<ForkJoin>(threads);
  }
}

template <class F>
void Agent::for_each_critic(F&& f) {
  if (pool_.p) {
    pool_.p->run(o_.n_critics, f);
  } else {
    for (int n = 0; n < o_.n_critics; ++n) f(n);
  }
}

float Agent::alpha() const { return std::exp(log_alpha_); }

Status Agent::update(const BatchView& b, UpdateStats* stats, float* td_errors) {
  for (nn::Index j = 0; j < noise_pi_.size(); ++j) noise_pi_.data()[j] = static_cast<float>(rng_.normal());
  for (nn::Index j = 0; j < noise_next_.size(); ++j) noise_next_.data()[j] = static_cast<float>(rng_.normal());
  return update_with_noise(b, noise_pi_.data(), noise_next_.data(), stats, td_errors);
}

Status Agent::update_with_noise(const BatchView& b, const float* noise_pi, const float* noise_next,
                                UpdateStats* stats, float* td_errors) {
  if (b.size != o_.batch_size)
    return Error{"TQC update: batch of " + std::to_string(b.size) + " where batch_size is " +
                 std::to_string(o_.batch_size)};
  if (b.weight != nullptr)
    for (int j = 0; j < b.size; ++j)
      if (!(b.weight[j] >= 0) || !std::isfinite(b.weight[j]))
        return Error{"TQC update: importance weight " + std::to_string(j) + " is " + std::to_string(b.weight[j]) +
                     " (must be finite and >= 0)"};
  UpdateStats st;
  // sb3: ent_coef = exp(log_ent_coef) before its optimizer step, used by targets and actor loss.
  const float alpha = std::exp(log_alpha_);
  st.alpha = alpha;
  compute_targets(b, noise_next, alpha);
  st.critic_loss = critic_step(b, td_errors);
  if (!actor_frozen_) actor_and_alpha_step(b, noise_pi, alpha, st);
  for_each_critic([&](int n) { nn::polyak_update<float>(targets_[n].params(), critics_[n].params(), o_.tau); });
  ++updates_;
  if (stats) *stats = st;
  return Status::Ok();
}

// z = r + (1 - terminal) gamma (atoms - alpha log pi(a'|s')), the K = N (M - d) smallest pooled
// atoms of the target critics at (s', a'). sb3 sorts and keeps the first K; the loss is a sum over
// targets, so only the set matters and a selection (nth_element) gives the same loss.
void Agent::compute_targets(const BatchView& b, const float* noise_next, float alpha) {
  const nn::Index B = b.size, A = o_.act_size, O = o_.obs_size, M = o_.n_quantiles;
  const nn::ConstMatrixMap<float> next_obs(b.next_obs, O, B);
  const auto head = actor_.forward(next_obs, actor_ws_);
  head_next_.forward(head, nn::ConstMatrixMap<float>(noise_next, A, B));
  sa_.topRows(O) = next_obs;
  sa_.bottomRows(A) = head_next_.action();
  for_each_critic([&](int n) {
    const auto q = targets_[n].forward(sa_, critic_ws_[static_cast<std::size_t>(n)]);
    pooled_.middleRows(n * M, M) = q;
  });
  const nn::Index K = o_.target_atoms();
  const auto log_prob = head_next_.log_prob();
  for (nn::Index j = 0; j < B; ++j) {
    float* col = pooled_.col(j).data();
    std::nth_element(col, col + K, col + pooled_.rows());
    const float not_done = 1.0f - b.terminal[j];
    const float ent = alpha * log_prob(0, j);
    for (nn::Index k = 0; k < K; ++k)
      target_atoms_(k, j) = b.reward[j] + not_done * o_.gamma * (col[k] - ent);
  }
}

// Each critic against the same targets. The loss is the mean over critics of each critic's
// mean pairwise loss (identical to the mean over the pooled (B, N, M, K) tensor), so each critic
// runs forward, loss, backward and its Adam step in turn on one workspace. The weighted loss is
// likewise the mean over critics of each critic's L_w; the TD error the mean of their mean |delta|.
float Agent::critic_step(const BatchView& b, float* td_errors) {
  const nn::Index B = b.size, A = o_.act_size, O = o_.obs_size;
  sa_.topRows(O) = nn::ConstMatrixMap<float>(b.obs, O, B);
  sa_.bottomRows(A) = nn::ConstMatrixMap<float>(b.act, A, B);
  double total = 0;
  const float inv_n = 1.0f / static_cast<float>(o_.n_critics);
  const bool prioritized = b.weight != nullptr || td_errors != nullptr;
  if (td_errors != nullptr) std::fill_n(td_errors, B, 0.0f);
  for_each_critic([&](int n) {
    const auto i = static_cast<std::size_t>(n);
    const auto q = critics_[i].forward(sa_, critic_ws_[i]);
    critic_loss_[i] = !prioritized ? loss_[i].evaluate(q, target_atoms_, d_q_[i])
                                   : loss_[i].evaluate_weighted(q, target_atoms_, b.weight, d_q_[i],
                                                                td_errors ? abs_td_[i].data() : nullptr);
    d_q_[i] *= inv_n;
    critics_[i].backward(d_q_[i], critic_ws_[i], nn::ParamGrad::kOverwrite, nn::InputGrad::kSkip);
    nn::adam_step<float>(critic_adam_o_, critic_adam_[i], critics_[i].params(), critics_[i].grads());
  });
  // The sums over critics in critic order, whichever thread ran each.
  for (std::size_t i = 0; i < critics_.size(); ++i) {
    total += critic_loss_[i];
    if (td_errors != nullptr)
      for (nn::Index j = 0; j < B; ++j) td_errors[j] += inv_n * abs_td_[i][j];
  }
  return static_cast<float>(total * inv_n);
}

void Agent::actor_and_alpha_step(const BatchView& b, const float* noise_pi, float alpha,
                                 UpdateStats& st) {
  const nn::Index B = b.size, A = o_.act_size, O = o_.obs_size, M = o_.n_quantiles;
  const nn::ConstMatrixMap<float> obs(b.obs, O, B);
  const auto head = actor_.forward(obs, actor_ws_);
  head_pi_.forward(head, nn::ConstMatrixMap<float>(noise_pi, A, B));
  sa_.topRows(O) = obs;
  sa_.bottomRows(A) = head_pi_.action();
  // d(actor loss)/dQ_nm = -1 / (B N M); the critics' parameter gradients are not needed.
  const float dq = -1.0f / static_cast<float>(B * o_.n_critics * M);
  for_each_critic([&](int n) {
    const auto i = static_cast<std::size_t>(n);
    d_q_[i].setConstant(dq);
    const auto q = critics_[i].forward(sa_, critic_ws_[i]);
    q_sum_[i] = q.colwise().sum();
    const auto dx = critics_[i].backward(d_q_[i], critic_ws_[i], nn::ParamGrad::kSkip, nn::InputGrad::kCompute);
    d_input_[i] = dx.bottomRows(A);
  });
  d_action_.setZero();
  q_mean_.setZero();
  for (std::size_t i = 0; i < critics_.size(); ++i) {
    q_mean_ += q_sum_[i];
    d_action_ += d_input_[i];
  }
  q_mean_ /= static_cast<float>(o_.n_critics * M);
  const auto log_prob = head_pi_.log_prob();
  st.actor_loss = (alpha * log_prob - q_mean_).mean();
  st.q_mean = q_mean_.mean();
  st.entropy = -log_prob.mean();
  d_log_prob_.setConstant(alpha / static_cast<float>(B));
  const auto d_head = head_pi_.backward(d_action_, d_log_prob_);
  if (o_.bc_weight > 0.0f && b.demo_from >= 0) {
    // Behaviour cloning on the mean rows of the head. lambda is treated as a constant; at least
    // bc_weight (a fresh critic's |Q| is near 0).
    const float lambda = o_.bc_weight * std::max(1.0f, q_mean_.cwiseAbs().mean());
    d_head_bc_ = d_head;
    auto d_mean = d_head_bc_.topRows(A);
    st.bc_error = add_bc_gradient_on_mean(head.topRows(A), b.act, b.demo_from, lambda, bc_action_, bc_grad_, d_mean);
    actor_.backward(d_head_bc_, actor_ws_, nn::ParamGrad::kOverwrite, nn::InputGrad::kSkip);
  } else {
    actor_.backward(d_head, actor_ws_, nn::ParamGrad::kOverwrite, nn::InputGrad::kSkip);
  }
  nn::adam_step<float>(actor_adam_o_, actor_adam_, actor_.params(), actor_.grads());

  // Entropy coefficient: loss = -mean(log_alpha (log pi + target_entropy)).
  const float mean_term = log_prob.mean() + o_.resolved_target_entropy();
  st.alpha_loss = -log_alpha_ * mean_term;
  if (o_.learn_alpha) {
    log_alpha_grad_[0] = -mean_term;
    nn::VectorMap<float> p(&log_alpha_, 1);
    nn::adam_step<float>(alpha_adam_o_, alpha_adam_, p, log_alpha_grad_);
  }
}

void Agent::act(const float* obs, int n, float* actions, bool deterministic, Rng& rng) {
  const nn::Index A = o_.act_size;
  const auto head = actor_.forward(nn::ConstMatrixMap<float>(obs, o_.obs_size, n), act_ws_);
  nn::MatrixMap<float> out(actions, A, n);
  if (deterministic) {
    nn::SquashedGaussian<float>::mean_action(head, out);
    return;
  }
  if (noise_act_.cols() < n) noise_act_.resize(A, n);
  auto noise = noise_act_.leftCols(n);
  for (nn::Index j = 0; j < A * n; ++j) noise.data()[j] = static_cast<float>(rng.normal());
  head_act_.forward(head, noise);
  out = head_act_.action();
}

}  // namespace rdip::tqc
