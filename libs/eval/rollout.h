// The evaluator's rollouts, inside rdip::eval (no other target includes this header): a batch of
// instances stepped with the policy — with the deployed controller's LQR catch and run-time plans
// when asked for — the perturbed starts, and the options prepared for one policy.
// evaluator.cpp (the matrix, reward and recovery) and robustness.cpp run them.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "control/policy_controller.h"
#include "core/result.h"
#include "core/rng.h"
#include "env/batch_env.h"
#include "eval/evaluator.h"
#include "mpc/planned_controller.h"

namespace rdip::eval::detail {

// Instances stepped with the policy for a fixed number of agent steps. An instance whose episode
// ends (a limit violated, or a non-finite state) has failed and is not looked at again; the
// environment's own time limit is set past the horizon so that it never resets one mid-trial.
class Rollout {
 public:
  // With `lqr` the policy's action is replaced by the LQR's wherever the instance's catch switch
  // says so (the deployed controller); without, the policy alone.
  Rollout(policy::Policy& policy, env::BatchEnv env, const control::LqrController* lqr = nullptr,
          const control::PolicyControllerOptions& catch_options = {})
      : policy_(policy), env_(std::move(env)), lqr_(lqr), switches_(env_.size(), control::CatchSwitch(catch_options)),
        alive_(env_.size(), 1), inside_(env_.size(), 0), returns_(env_.size(), 0.0), actions_(env_.size()) {}

  env::BatchEnv& env() { return env_; }

  // Plan every action (the controller's action as the prior) with these planners, one per
  // thread; each plan's noise from (seed, instance, step).
  void plan_with(std::vector<mpc::PlannedController>* planners, std::uint64_t seed) {
    planners_ = planners, plan_seed_ = seed;
  }

  // Also accumulate the reward breakdown (reward episodes only): steps from `final_from` on
  // count toward the final factors.
  void track(RewardBreakdown* b, int final_from) { breakdown_ = b, final_from_ = final_from; }

  // Steps `steps` agent steps; counts, per instance, the trailing steps within tolerance of
  // `targets[i]` (reset to 0 whenever it leaves).
  void run(int steps, const std::vector<model::Equilibrium>& targets, const Tolerance& tol);
  // The breakdown's sums turned into means; call once after the last run().
  void finish_breakdown(const std::vector<model::Equilibrium>& targets);
  bool alive(int i) const { return alive_[i] != 0; }
  int inside(int i) const { return inside_[i]; }
  void reset_inside(int i) { inside_[i] = 0; }
  double episode_return(int i) const { return returns_[i]; }

 private:
  int steps_per_second() const;
  // The step's factors, from the state it ended in (as the reward) under the action it applied.
  std::array<double, 7> factors(int i, model::Equilibrium target) const;
  void add_to_per_second(int k, int i, double r, const model::Equilibrium* target);
  void add_to_final(int i, double r, model::Equilibrium target);
  // The planned actions of this step's live instances, in contiguous shares over the planners.
  void plan(const std::vector<model::Equilibrium>& targets);
  std::uint64_t plan_seed(int i) const;  // splitmix64 of (seed, instance, step)

  policy::Policy& policy_;
  env::BatchEnv env_;
  const control::LqrController* lqr_;
  std::vector<mpc::PlannedController>* planners_ = nullptr;
  std::uint64_t plan_seed_ = 0;
  long steps_run_ = 0;
  std::vector<control::CatchSwitch> switches_;
  std::vector<char> alive_;
  std::vector<int> inside_;
  std::vector<double> returns_;
  std::vector<float> actions_;
  std::vector<float> held_ = std::vector<float>(static_cast<std::size_t>(env_.size()), 0.0f);  // last applied
  RewardBreakdown* breakdown_ = nullptr;
  int final_from_ = 0;
  long final_steps_ = 0;
  std::vector<long> factor_steps_;  // per second: the steps its factor sums hold
};

// An equilibrium's state with the start noise of `o` drawn from `r` (three angles, then three rates).
model::State perturbed(model::Equilibrium ep, const EvalOptions& o, Rng& r);

// Agent steps in `seconds` of the environment.
int steps_of(double seconds, const env::EnvOptions& e);

// The options as the policy needs them (its observation encoding, rate scale and action scale)
// and the deployed controller's LQR when asked for.
struct Prepared {
  EvalOptions o;
  std::optional<control::LqrController> lqr;
  std::vector<mpc::PlannedController> planners;  // with o.plan: one per plan thread
  const control::LqrController* catcher() const { return lqr ? &*lqr : nullptr; }
  // A rollout of the prepared controller (planned when asked for; `tag` tells its plans' seeds
  // from another rollout's of the same evaluation).
  Rollout rollout(policy::Policy& policy, env::BatchEnv env, std::uint64_t tag);
};

Result<Prepared> prepare(const policy::Policy& policy, const EvalOptions& options);

// The mean return of o.reward_episodes episodes of the environment's start distribution with
// random targets, instance k drawn from Rng(env_seed + k); their breakdown into `b` if given.
Result<double> reward_episodes(policy::Policy& policy, Prepared& prep, std::uint64_t env_seed, RewardBreakdown* b);

// The matrix, the mean reward (unless !with_reward) and recovery, in that order from one Rng.
Result<EvalReport> run_evaluation(policy::Policy& policy, const EvalOptions& options, bool with_reward);

}  // namespace rdip::eval::detail
