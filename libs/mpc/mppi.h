// A sampling model-predictive controller (MPPI: Williams et al. 2017, information-theoretic
// form) on the training environment's own model, reward and limits: a reference for what the
// reward of Eq. (16) allows, against which a learned policy's mean reward can be read (the
// paper's 897 of 1000). It plans from the state it is given on the nominal model; as a deployed
// controller, from the measured state: mpc/planned_controller.h.
//
// Each control step (one agent step, `substeps` RK4 steps of Eq. (6) with u held):
//  - `samples` input sequences over `horizon` agent steps: the current plan plus smooth noise
//    (Gaussian knots every `knot_steps`, linearly interpolated; sample 0 is the plan itself and
//    sample 1 zero, so neither is lost to the noise);
//  - each rolled out from the state in the environment itself (libs/env: its physics, reward
//    and limits; a violated limit ends that sample's score, as it ends the episode), scored by
//    the sum of Eq. (16) rewards. With a prior (a closed-loop controller, e.g. a policy), a
//    sample's input is the prior's action at the sample's own state plus the plan: the plan is
//    a residual on the prior, and sample 1 is the prior alone;
//  - the plan becomes the softmax-weighted mean of the samples, with the temperature
//    `temperature` times the scores' standard deviation (scale-free);
//  - the first input is applied and the plan shifts by one step (the last input repeated).
// Pure but for the noise generator, deterministic for a seed. Not thread-safe.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/result.h"
#include "core/rng.h"
#include "env/batch_env.h"
#include "env/options.h"
#include "model/dynamics.h"

namespace rdip::mpc {

struct MppiOptions {
  int samples = 256;         // input sequences per iteration
  int horizon = 150;         // agent steps planned ahead (1.5 s at 10 ms)
  int iterations = 1;        // refinements of the plan per control step
  int knot_steps = 5;        // agent steps between noise knots
  double sigma = 0.4;        // noise std, in action units (u / u_max)
  double temperature = 0.1;  // softmax temperature, in standard deviations of the scores
  std::uint64_t seed = 0;

  // Bounds before allocation (issue 27): samples x horizon rollouts are held per iteration.
  static constexpr int kMaxSamples = 65536;
  static constexpr int kMaxHorizon = 10000;  // 100 s
  static constexpr int kMaxIterations = 1000;

  std::vector<std::string> validate() const;
};

// A closed-loop base controller: fills actions[i] (action units) for each instance i of `env`
// from its observation or state, and locked[i] = 1 where its action must be applied as it is
// (the deployed controller's LQR catch: no residual there); `restart` is true on a rollout's
// first step (reset any state the prior keeps per instance).
using Prior = std::function<void(const env::BatchEnv& env, bool restart, float* actions, char* locked)>;

class Mppi {
 public:
  // The rollouts run in an environment with `env`'s options (model, reward, limits, observation
  // encoding; no truncation inside a horizon). Errors: invalid options (every problem, one line).
  static Result<Mppi> create(const env::EnvOptions& env, const MppiOptions& options, Prior prior = {});

  // Plans from x toward `target` and returns the input to apply now, in action units [-1, 1].
  // `base` is the prior's action at x (ignored without a prior): the result is base + plan[0],
  // or base itself when `locked` (no planning then; the plan still moves on by one step).
  // `held`: the input (action units) the plant still holds over the first latency_steps of the
  // step (the one applied last; only with latency).
  double act(const model::State& x, model::Equilibrium target, double base = 0.0, bool locked = false,
             double held = 0.0);
  // Forgets the plan (a new episode).
  void reset();
  // Restarts the noise generator from `seed` (a plan that must not depend on the calls before).
  void reseed(std::uint64_t seed) { rng_ = Rng(seed); }
  // The last iteration's best and mean sampled score (undiscounted reward over the horizon).
  double best_score() const { return best_; }
  double mean_score() const { return mean_; }

 private:
  Mppi(env::BatchEnv rollouts, const MppiOptions& o, Prior prior);
  void iterate(const model::State& x, model::Equilibrium target);

  env::BatchEnv env_;  // `samples` instances
  MppiOptions o_;
  Prior prior_;
  Rng rng_;
  std::vector<double> plan_;    // horizon, action units
  std::vector<double> inputs_;  // samples x horizon, action units (residual with a prior), sample-major
  std::vector<double> scores_, weights_, knots_;
  std::vector<float> base_, actions_;
  std::vector<char> alive_, locked_;
  env::StepOutput out_;
  double best_ = 0, mean_ = 0;
  double held_ = 0;
};

}  // namespace rdip::mpc
