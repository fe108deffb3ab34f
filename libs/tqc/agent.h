// The TQC agent (Kuznetsov et al. 2020) as stable-baselines3-contrib's TQC.train() computes one
// gradient step, on libs/nn. One update, for a batch (s, a, r, s', terminal):
//   1. targets: a' ~ pi(s'), the N target critics' M atoms at (s', a') pooled per sample, the
//      top d*N dropped, z = r + (1 - terminal) gamma (atom - alpha log pi(a'|s'));
//   2. critics: the pairwise quantile Huber loss of each critic's atoms at (s, a) against z
//      (kappa = 1, tau_i = (i + 0.5) / M, mean reduction), one Adam step;
//   3. actor: a~ ~ pi(s) reparameterised, loss mean(alpha log pi(a~|s) - mean_{n,m} Q_nm(s, a~))
//      through the just-updated critics, one Adam step;
//   4. entropy: loss -mean(log_alpha (log pi(a~|s) + target_entropy)), one Adam step on log_alpha;
//      alpha = exp(log_alpha) taken before this step is the one used in 1 and 3, as in sb3;
//   5. Polyak averaging of the target critics with tau.
// Prioritized replay (Schaul et al. 2016), optional: with importance weights w_b given, step 2's
// loss is each sample's quantile Huber loss times w_b, averaged (nn/quantile_huber.h, L_w); the
// actor and entropy steps are unweighted. Each sample's TD error, for its new priority, is the
// mean absolute quantile TD error, mean over critics n, quantiles i and target atoms k of
// |z_k - Q_ni(s, a)| (the critics before this step). Without weights the update is sb3-contrib's,
// bit for bit (weights of exactly 1 give the same bits too).
// All buffers are sized at creation for options.batch_size: update() does not allocate.
// Threads: set_threads(2) runs the critics' parts of an update (the target critics' forward,
// each critic's step, the critics' forward and backward under the actor's loss, Polyak) side by
// side, one job per critic, each on its own workspaces; the sums over critics are taken after,
// in critic order, so an update gives the same bits on any number of threads.
// Not thread-safe (one caller at a time).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/fork_join.h"
#include "core/result.h"
#include "core/rng.h"
#include "nn/adam.h"
#include "nn/mlp.h"
#include "nn/quantile_huber.h"
#include "nn/squashed_gaussian.h"
#include "tqc/options.h"

namespace rdip::tqc {

// A minibatch, column-major features x batch (one contiguous column per transition).
struct BatchView {
  int size = 0;
  const float* obs = nullptr;       // obs_size x size
  const float* act = nullptr;       // act_size x size, in [-1, 1]
  const float* reward = nullptr;    // size
  const float* next_obs = nullptr;  // obs_size x size
  const float* terminal = nullptr;  // size, 1 where the next state's value is 0
  const float* weight = nullptr;    // size, importance weights (prioritized replay); null: all 1
  int demo_from = -1;               // columns [demo_from, size) are demonstrations (behaviour
                                    // cloning with TqcOptions::bc_weight); -1: none
};

struct UpdateStats {
  float critic_loss = 0;
  float actor_loss = 0;
  float alpha = 0;        // the entropy coefficient this update used
  float alpha_loss = 0;
  float bc_error = 0;     // mean ||a - a_demo||^2 over the demonstration columns (0: none)
  float q_mean = 0;       // mean over batch, critics and atoms of Q(s, a~)
  float entropy = 0;      // -mean log pi(a~|s)
};


class Agent {
 public:
  // Errors: invalid options (every problem, one line).
  static Result<Agent> create(const TqcOptions& options);

  const TqcOptions& options() const { return o_; }
  std::int64_t updates() const { return updates_; }
  float alpha() const;
  float log_alpha() const { return log_alpha_; }

  // One gradient step. batch.size must equal options().batch_size; batch.weight, when given,
  // must be finite and >= 0 (else an error, and nothing changes). td_errors (batch.size), when
  // not null, receives each sample's TD error (see above).
  Status update(const BatchView& batch, UpdateStats* stats = nullptr, float* td_errors = nullptr);
  // The same step with the reparameterisation noise given (act_size x batch each, standard
  // normal): for golden tests against a reference implementation.
  Status update_with_noise(const BatchView& batch, const float* noise_pi, const float* noise_next,
                           UpdateStats* stats = nullptr, float* td_errors = nullptr);

  // Actions in [-1, 1] for n observations (obs_size x n): tanh(mean) when deterministic, else a
  // sample of the squashed Gaussian with noise from `rng`. Buffers grow once to the largest n.
  void act(const float* obs, int n, float* actions, bool deterministic, Rng& rng);

  // Checkpoint: the options' shapes, all weights (actor, critics, targets), Adam moments,
  // log alpha, the update counter and the generator, in one versioned file written atomically.
  // Loading into an agent of other shapes is an error naming the difference; on any error the
  // agent is unchanged.
  Status save_checkpoint(const std::string& path) const;
  Status load_checkpoint(const std::string& path);

  // The networks, for policy export, golden tests and inspection.
  nn::Mlp<float>& actor() { return actor_; }
  const nn::Mlp<float>& actor() const { return actor_; }
  nn::Mlp<float>& critic(int i) { return critics_[static_cast<std::size_t>(i)]; }
  nn::Mlp<float>& target(int i) { return targets_[static_cast<std::size_t>(i)]; }
  void set_log_alpha(float v) { log_alpha_ = v; }
  // Threads for update(), the caller's included (1 by default); not part of a checkpoint, the
  // bits do not depend on it.
  void set_threads(int threads);
  int threads() const { return pool_.p ? pool_.p->threads() : 1; }
  // Frozen, update() trains the critics only (steps 1, 2 and 5): the actor and alpha stay as
  // they are, e.g. while fresh critics learn the value of a policy loaded from a file.
  void set_actor_frozen(bool frozen) { actor_frozen_ = frozen; }
  bool actor_frozen() const { return actor_frozen_; }

 private:
  explicit Agent(const TqcOptions& o);
  void compute_targets(const BatchView& b, const float* noise_next, float alpha);
  float critic_step(const BatchView& b, float* td_errors);
  template <class F>
  void for_each_critic(F&& f);  // f(n) for every critic, on the pool's threads when set
  void actor_and_alpha_step(const BatchView& b, const float* noise_pi, float alpha, UpdateStats& st);

  TqcOptions o_;
  nn::AdamOptions actor_adam_o_, critic_adam_o_, alpha_adam_o_;
  nn::Mlp<float> actor_;
  std::vector<nn::Mlp<float>> critics_, targets_;
  nn::AdamState<float> actor_adam_;
  std::vector<nn::AdamState<float>> critic_adam_;
  float log_alpha_ = 0;
  nn::AdamState<float> alpha_adam_;
  Rng rng_;
  std::int64_t updates_ = 0;
  bool actor_frozen_ = false;
  // The update's threads (null: one). A copy of the agent gets threads of its own.
  struct Pool {
    std::unique_ptr<ForkJoin> p;
    Pool() = default;
    Pool(const Pool& o) : p(o.p ? std::make_unique<ForkJoin>(o.p->threads()) : nullptr) {}
    Pool(Pool&&) noexcept = default;
    Pool& operator=(const Pool& o) { return *this = Pool(o); }
    Pool& operator=(Pool&&) noexcept = default;
  } pool_;
  // One per critic (N = 1 each); the mean over critics is taken here.
  std::vector<nn::QuantileHuberLoss<float>> loss_;

  // Workspaces, all sized for batch_size at creation; those in vectors are one per critic.
  nn::SquashedGaussian<float> head_pi_, head_next_, head_act_;
  nn::MlpWorkspace<float> actor_ws_, act_ws_;
  std::vector<nn::MlpWorkspace<float>> critic_ws_;
  nn::Matrix<float> noise_pi_, noise_next_;  // act x B
  nn::Matrix<float> noise_act_;              // act x (largest n given to act)
  nn::Matrix<float> sa_;                     // (obs + act) x B: critic input
  nn::Matrix<float> pooled_;                 // N*M x B: target atoms before truncation
  nn::Matrix<float> target_atoms_;           // K x B
  std::vector<nn::Matrix<float>> d_q_;       // M x B
  std::vector<nn::Matrix<float>> q_sum_;     // 1 x B: sum over atoms of Q(s, a~)
  std::vector<nn::Matrix<float>> d_input_;   // act x B: dQ/da~ through one critic
  std::vector<double> critic_loss_;          // each critic's loss in a step
  nn::Matrix<float> d_action_;               // act x B
  nn::Matrix<float> d_log_prob_;             // 1 x B
  nn::Matrix<float> d_head_bc_;              // 2 act x B: d_head with behaviour cloning
  nn::Matrix<float> bc_action_, bc_grad_;    // act x B: tanh(mean) and dL_bc/da
  nn::Matrix<float> q_mean_;                 // 1 x B
  nn::Vector<float> log_alpha_grad_;         // 1
  std::vector<nn::Vector<float>> abs_td_;    // B: one critic's mean |TD error| per sample
};

// A checkpoint with the caller's state file beside it (the local trainer's trainer.state, the
// learner's learner.state): both written whole as CKPT.next and STATE.next, then renamed over the
// last pair, the agent first. A crash before the renames keeps the last pair; one between them
// leaves STATE.next alone, which recover_checkpoint_pair puts in place. Call that before loading.
Status save_checkpoint_pair(const Agent& agent, const std::string& ckpt_path, const std::string& state_path,
                            const std::vector<std::uint8_t>& state);
Status recover_checkpoint_pair(const std::string& ckpt_path, const std::string& state_path);

}  // namespace rdip::tqc
