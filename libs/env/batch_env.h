// The paper's training environment (§3.1, §3.3) for many RDIPs at once.
//
// Each instance k: a random start of Eq. (15) and a target EP (Table 3) per episode, drawn from
// its own Rng(seed + k), so an instance's episodes do not depend on the batch size; 1 ms RK4
// physics with the action held for `substeps` steps; observation of Eq. (13); reward of
// Eq. (16); termination on a violated limit, truncation at episode_steps. Episodes that end are
// reset at once (auto-reset): step() reports the transition's next observation and flags, and
// observations() already holds the new episode's first observation.
//
// A state that turns NaN or Inf flags the transition `nonfinite` (its next observation and reward
// are zeroed: nothing non-finite leaves the environment), resets that instance and is counted;
// it never aborts. Not thread-safe; one BatchEnv per thread.
//
// Options beyond the paper (EnvOptions: encoders, latency_steps, param_spread; all off by
// default) model the deployed path and randomise the physics per episode; off, they cost nothing.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "core/binary_io.h"
#include "core/result.h"
#include "core/rng.h"
#include "env/options.h"
#include "estimation/compensated_difference.h"
#include "estimation/observer.h"
#include "model/batch_rk4.h"

namespace rdip::env {

// How a transition ended. kNone: the episode goes on.
enum class EndReason : std::uint8_t { kNone = 0, kTerminated = 1, kTruncated = 2, kNonFinite = 3 };

// Per-step results for the whole batch. Sized by BatchEnv::step.
struct StepOutput {
  std::vector<float> next_obs;            // num_envs x obs_size, instance-major
  std::vector<float> reward;              // num_envs
  std::vector<EndReason> end;             // num_envs
  std::vector<float> episode_return;      // sum of rewards of an episode that ended here, else 0
  std::vector<std::int32_t> episode_length;  // its agent steps, else 0

  // Bootstrapping: terminal transitions (limit violated) are the only ones whose value is 0.
  bool terminal(std::size_t i) const { return end[i] == EndReason::kTerminated; }
  bool done(std::size_t i) const { return end[i] != EndReason::kNone; }
};

struct EnvStats {
  std::uint64_t agent_steps = 0;
  std::uint64_t episodes = 0;          // episodes ended, for any reason
  std::uint64_t terminations = 0;      // limit violations
  std::uint64_t truncations = 0;       // time limit
  std::uint64_t nonfinite_resets = 0;  // NaN/Inf states
};

class BatchEnv {
 public:
  // Errors: invalid options (every problem, one line), num_envs < 1.
  static Result<BatchEnv> create(const EnvOptions& options, int num_envs);

  int size() const { return n_; }
  int obs_size() const { return obs_size_; }
  static constexpr int kActionSize = 1;
  const EnvOptions& options() const { return options_; }

  // Observations to act on: num_envs x obs_size, instance-major (one contiguous row per instance,
  // i.e. column-major features x batch for Eigen).
  const float* observations() const { return obs_.data(); }

  // Applies actions in [-1, 1] (clipped; scaled by u_max) for one agent step.
  void step(const float* actions, StepOutput& out);

  // Starts instance i afresh from `x` toward `target` (evaluation and scenarios): a new episode,
  // so with param_spread it draws the episode's parameters.
  void reset_to(int i, const model::State& x, model::Equilibrium target);
  // Changes instance i's state within its episode (an impulse): its step count, return,
  // parameters, held action and the encoders' rate history go on. The observation follows as
  // if the state were sensed now without a new sample: exact axes at once, quantised angles
  // re-read, estimated rates from the next 1 ms sample on.
  void set_state(int i, const model::State& x);
  // Sets the action (in [-1, 1]) instance i holds over its next step's first latency_steps: the
  // one a running controller applied last (a new episode holds 0). No effect without latency.
  void set_held_action(int i, double a);
  // Starts every instance afresh from its own generator: a new Eq. (15) start and target.
  void reset_all();

  model::State state(int i) const { return x_.get(static_cast<std::size_t>(i)); }
  // What the observation was built from: the state as the encoders report it (encoders), else
  // the true state.
  model::State measured(int i) const;
  // Instance i's physical parameters this episode (options().params without param_spread).
  const model::Params& params(int i) const;
  model::Equilibrium target(int i) const { return target_[i]; }
  int episode_step(int i) const { return t_[i]; }
  const EnvStats& stats() const { return stats_; }

  // Snapshot of every instance (state, target, step, return, generator) and the counters, so a
  // resumed run continues exactly. load() refuses a snapshot of another batch size or
  // observation size, leaving the environment unchanged.
  void save(BinaryWriter& w) const;
  Status load(BinaryReader& r);
  const Rng& rng(int i) const { return rng_[i]; }

 private:
  BatchEnv(const EnvOptions& options, int num_envs);
  void reset(int i);
  void write_observation(int i, float* dst) const;
  void draw_params(int i);
  void prime_encoders(int i);
  void predict_estimates(const double* u);
  void sense(int i, bool new_sample, double u = 0.0);
  void advance(const double* u, int steps);

  EnvOptions options_;
  model::Coefficients h_;
  int n_ = 0;
  int obs_size_ = 0;
  model::StateBatch x_;
  std::vector<double> u_;
  std::vector<model::Equilibrium> target_;
  std::vector<int> t_;
  std::vector<double> return_;
  std::vector<Rng> rng_;
  std::vector<float> obs_;
  EnvStats stats_;
  // param_spread > 0 only: each instance's parameters and their coefficients.
  std::vector<model::Params> params_;
  model::CoefficientBatch hb_;
  // latency_steps > 0 only: the new actions while the previous ones (u_) are still held.
  std::vector<double> u_next_;
  // encoders.on() only: per instance the measured state, the samples since the episode began and
  // the rate estimators of theta, alpha, beta.
  std::vector<model::State> measured_;
  std::vector<std::int64_t> samples_;
  std::vector<std::array<rig::RateEstimator, 3>> rate_;
  // encoders.rates kObserver or kCompensated only: per instance that estimate (on the nominal
  // model).
  std::vector<estimation::StateObserver> observer_;
  std::vector<estimation::CompensatedDifference> compensated_;
  model::StateBatch predicted_;  // their predictions of the next sample, all at once (predict_estimates)
};

}  // namespace rdip::env
