// Short-horizon actor-critic (Xu et al. 2022, "Accelerated Policy Learning with Parallel
// Differentiable Simulation"): the analytic gradient of short windows of the return, with a
// learned value at each window's end standing for the rest.
//
// `envs` episodes run side by side on the model (starts, targets and, with env.param_spread,
// parameters as env::BatchEnv draws them; each `episode_steps` long unless a limit ends it). Each iteration runs every episode
// `window` agent steps further and ascends, for the deterministic policy a = tanh(mlp(o)),
//   J = mean_i [ sum_{t < T_i} gamma^t r_t + gamma^T_i V(x_T_i) ]
// (T_i: the window's end, or the episode's; no V where a limit ended it), with the gradient
// through the model, the reward and the network as in apg.h, and dV/dx from the critic's
// backward pass at the window's end. The critic V (an MLP on the same observation) is then fitted
// to TD(lambda) targets of the window's steps, bootstrapped on a Polyak-averaged copy of itself.
// With train_actor off only the critic learns (a warm-up on the start policy's own episodes).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/result.h"
#include "core/rng.h"
#include "env/options.h"
#include "model/dynamics.h"
#include "nn/adam.h"
#include "nn/mlp.h"
#include "policy/policy.h"

namespace rdip::apg {

struct ShacOptions {
  env::EnvOptions env;            // starts, targets, limits, reward, param_spread (the policy's encoding)
  int envs = 64;                  // episodes side by side
  int window = 32;                // agent steps per update
  int episode_steps = 600;        // an episode's length before it starts afresh
  double gamma = 0.99;
  double lambda = 0.95;           // of the critic's TD(lambda) targets
  double actor_lr = 1e-5;
  double critic_lr = 3e-4;
  double actor_grad_clip = 1.0;   // the actor gradient's norm is capped at this (0: off)
  int critic_steps = 16;          // critic minibatch steps per iteration
  int critic_batch = 256;
  double target_tau = 0.02;       // Polyak step of the critic's target copy per iteration
  std::vector<nn::Index> critic_hidden{256, 256};
  std::uint64_t seed = 0;

  std::vector<std::string> validate() const;
};

struct ShacIteration {
  int iteration = 0;
  double window_objective = 0;    // J of the window (before the update)
  double critic_loss = 0;         // mean squared TD(lambda) error over the critic's steps
  double mean_value = 0;          // of the critic at the window's starts
  double actor_grad_norm = 0;     // before the clip
  int episodes_ended = 0;
  double ended_return = 0;        // mean undiscounted return of the episodes that ended
};

class Shac {
 public:
  // Errors: invalid options; a policy whose sizes do not fit its encoding.
  static Result<Shac> create(const policy::Policy& start, const ShacOptions& options);
  Shac(Shac&&) noexcept;
  Shac& operator=(Shac&&) noexcept;
  ~Shac();

  Result<ShacIteration> step(bool train_actor);
  const policy::Policy& policy() const { return *policy_; }
  int iteration() const { return iteration_; }

  // The whole state (the actor, the critic and its target copy, both optimisers, the running
  // episodes, the generator, the iteration) for resuming: a run resumed from it continues exactly
  // as the uninterrupted run. load fails, leaving everything unchanged, on a truncated record or
  // one of other sizes (another network or number of episodes), naming it.
  Status save(std::ostream& out) const;
  Status load(std::istream& in);

 private:
  struct Window;  // the window's buffers, sized once (step allocates nothing of the window's size)
  Shac(const policy::Policy& start, const ShacOptions& options);
  // A new episode in slot i: its start, target and (with param_spread) parameters.
  model::State draw_start(int i, model::Equilibrium& target);
  model::State redraw(int i, std::uint64_t draw, model::Equilibrium& target);  // draw number `draw`

  ShacOptions o_;
  std::unique_ptr<policy::Policy> policy_;
  nn::Mlp<float> critic_, target_;
  nn::AdamState<float> actor_adam_, critic_adam_;
  std::vector<model::State> x_;
  std::vector<model::Equilibrium> goal_;
  std::vector<model::Coefficients> h_;     // each episode's model
  std::vector<std::uint64_t> draw_of_;     // each episode's draw (its parameters on resume)
  std::vector<int> steps_;
  std::vector<double> returns_;
  std::uint64_t draws_ = 0;
  Rng rng_;
  int iteration_ = 0;
  std::unique_ptr<Window> w_;
};

}  // namespace rdip::apg
