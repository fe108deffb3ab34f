// Analytic policy gradient: the exact gradient of a deterministic policy's closed-loop return
// with respect to its parameters, by backpropagation through time through the RDIP model and the
// policy network (Mora et al. 2021 "PODS"; Freeman et al. 2021 "Brax"; Xu et al. 2022 "SHAC").
//
// Episodes: `episodes` starts, targets (and parameters) drawn as the training environment draws
// them (env::BatchEnv with env.seed = seed: Eq. 15, or at rest near an equilibrium, or near the
// target), each run for `horizon` agent steps of the model (Eq. 6 under classic RK4, the
// action a = tanh(mlp(obs)) held for env.substeps physics steps of env.dt) with the reward of
// Eq. (16) at each step's end state (env/reward.h), ending where a limit is violated (the
// violating step's reward is env.termination_reward, a constant). The return J is the mean over
// the episodes of the summed rewards, as eval::mean_return measures it.
//
// Gradient: with x' = F(x, u) one agent step (its Jacobians by forward-mode automatic
// differentiation of the templated dynamics through the substeps), r = R(x', u), u = u_max a and
// a = tanh(mlp(o(x))), the adjoint l_t = dJ/dx_t runs backward from l_H = 0:
//   g_t = dR/du + l_{t+1}^T dF/du             (l_{t+1} here includes dR/dx')
//   l_t = (dF/dx)^T l_{t+1} + (do/dx)^T (dmlp/do)^T g_t u_max (1 - a^2),
// and the network's backward pass at each step accumulates g_t u_max (1 - a^2) into the
// parameters' gradient. |.| in Eq. (16) has the sign as its derivative (0 at 0). The violation
// of a limit is not differentiated (its step and everything after contribute nothing).
//
// The exact state only: encoders and latency must be off (their sensing is not differentiable as
// it stands); with env.param_spread each episode runs on its own parameters, as the environment
// draws them. Deterministic for a seed, whatever the thread count.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/result.h"
#include "env/options.h"
#include "policy/policy.h"

namespace rdip::apg {

struct RolloutOptions {
  env::EnvOptions env;  // starts, targets, limits, reward, u_max, substeps (the observation's
                        // encoding and rate scale are the policy's, as in the evaluator)
  int episodes = 64;
  int horizon = 300;         // agent steps per episode
  double adjoint_clip = 0;   // > 0: each episode's |l_t| (2-norm) capped at this (0: exact)
  int threads = 1;

  std::vector<std::string> validate() const;  // every problem, naming the field
};

struct ReturnGradient {
  double mean_return = 0;      // J
  std::vector<float> gradient; // dJ/dparams, in the layout of policy.mlp().params()
  double gradient_norm = 0;
  int terminated = 0;          // episodes a limit ended
  double max_adjoint = 0;      // the largest |l_t| seen (before any clip)
};

// Errors: invalid options; the policy's observation size is not its encoding's, or its action
// size is not 1.
Result<ReturnGradient> return_gradient(const policy::Policy& policy, const RolloutOptions& options,
                                       std::uint64_t seed);

}  // namespace rdip::apg
