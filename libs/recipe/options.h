// The options of making a policy for a rig (issue 28, `rdip make-policy`): the plant's
// parameters, the bar a policy must meet, and each stage's size. The defaults are the recipe that
// docs/training.md found to work on Table 2 (the stages' own headers say which runs); a budget
// in wall time caps the whole (recipe/plan.h).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "model/params.h"

namespace rdip::recipe {

// Issue 28's bar, measured on the plant's parameters: the deployed controller (the policy with
// the LQR catch) in every one of the 12 transitions and 4 holds, the policy alone in every cell,
// the policy alone's mean Eq. (16) reward over Eq. (15) episodes, and the deployed controller's
// worst cell with every parameter off by up to +-spread.
struct Bar {
  double deployed_cell = 0.95;
  double alone_cell = 0.90;
  double alone_reward = 820.0;
  double spread_cell = 0.80;
  double spread = 0.10;
  int trials = 20;             // per cell
  int reward_episodes = 400;

  std::vector<std::string> validate() const;  // every problem, naming the field
};

// Stage 1: TQC from scratch with the deployed controller in the loop (runs D, E and J of
// docs/training.md at once: starts at rest and holds in the mix, 2.5 s episodes, the LQR catch
// at level 2). A candidate is exported and scored every `candidate_every` transitions; the
// stage ends when one meets the teacher's bar (the deployed controller's cells and reward), or
// after `steps` transitions, or when the budget's share for it is spent.
struct TqcStage {
  std::int64_t steps = 8'000'000;          // transitions at most
  std::int64_t candidate_every = 100'000;  // transitions between candidates
  // Learners side by side, each on its own seed (seed + 1000 k) and core, their candidates
  // pooled: the stage ends at the first transition count where one met the teacher's bar, each
  // learner run to it.
  int learners = 1;
  int envs = 16;
  double updates_per_step = 0.5;
  std::int64_t learning_starts = 10'000;
  std::int64_t buffer = 1'000'000;
  double start_at_equilibrium = 0.5;
  double start_at_target = 0.15;
  int episode_steps = 250;
  double catch_level = 2.0;
  double teacher_cell = 0.95;     // the deployed controller's worst cell ...
  double teacher_reward = 780.0;  // ... and mean reward that end the stage early
  double checkpoint_every_s = 300;

  std::vector<std::string> validate() const;
};

// Stage 2: the catch distilled into the policy by DAgger (session 6, scripts/distill_catch.sh):
// the deployed controller of the stage-1 teacher labels the states its student reaches alone,
// and the student is fitted to all labels so far, round after round. The first `fast_rounds`
// rounds fit 20 epochs at lr 3e-4 (the best held-out epoch), the rest 8 epochs at 3e-5 with
// batch 512 (the last epoch: closer near the equilibria); from round `robust_from` on each
// round adds labels from starts near the target at rates up to 6 rad/s and from episodes with
// every parameter off by up to +-spread.
struct DaggerStage {
  int rounds = 14;
  int fast_rounds = 6;
  int robust_from = 11;
  std::int64_t labels = 200'000;  // per round (and per extra start mix)
  int episode_steps = 500;
  double spread = 0.10;

  std::vector<std::string> validate() const;
};

// Stage 3: the MPPI planner as DAgger's expert (docs/training.md, sessions 7 and 9; measured
// for the recipe in session 19): the student (the best DAgger round), deployed with the LQR
// catch, acts on Eq. (15) episodes; the planner, with the student as its prior and the plant's
// exact model, plans every state it visits afresh (no warm start: each label a function of the
// state) and labels it; the student is fitted to that round's labels only (8 epochs at lr 1e-4,
// batch 512, the last epoch), round after round.
struct PlannerStage {
  int rounds = 2;
  std::int64_t labels = 150'000;  // per round
  int episode_steps = 400;
  int samples = 64;               // MPPI: input sequences per step ...
  int horizon = 100;              // ... agent steps ahead (1 s) ...
  double sigma = 0.3;             // ... and the noise on the prior's action (action units)

  std::vector<std::string> validate() const;
};

// Stage 4: evolution strategies on the policy alone's closed-loop return (session 10,
// scripts/finetune_es.sh): `iterations` on the plant's parameters keeping the best validation,
// then `spread_iterations` with every episode's parameters off by up to +-spread, the last kept.
// While the best candidate is then still below the bar, or within `reward_margin` of its reward
// (the held-out report's figure may fall short of the selection's: Table 2 seed 2 met 820 with
// 820.9 on the selection seed and reported 819.8), up to `extra_rounds` more such pairs of parts
// run, each from the last, inside the stage's share of the budget.
struct EsStage {
  int iterations = 600;
  int spread_iterations = 200;
  int extra_rounds = 4;
  double reward_margin = 5.0;
  // The spread parts' objective: kAlone the policy alone's return under the spread; kDeployed
  // the deployed controller's (the policy with the LQR catch designed on the plant's parameters,
  // as the bar's spread cell runs it); kMixed half the episodes each way, the alone ones on the
  // plant's parameters. Measured in docs/training.md (session 22): kDeployed raises the cells
  // into EP3 under spread, but the nominal part after it takes them back.
  enum class SpreadObjective { kAlone, kDeployed, kMixed };
  SpreadObjective spread_objective = SpreadObjective::kAlone;
  // The spread parts keep the iterate that is best by the bar (recipe/candidate.h, scored at each
  // validation on a seed of its own) instead of the last.
  bool spread_keep_by_bar = false;
  int pairs = 16;
  int episodes = 32;
  int episode_steps = 600;
  double sigma = 0.01;
  double lr = 1e-3;
  int validate_every = 20;
  int validate_episodes = 400;
  double spread = 0.10;

  std::vector<std::string> validate() const;
};

struct RecipeOptions {
  std::string out_dir;
  model::Params params;        // the plant (the rig's identified parameters)
  std::string params_source;   // for the log and the report: the file, or "Table 2"
  std::uint64_t seed = 1;
  int threads = 2;             // TQC updates, labelling, fits' evaluations, ES (the result does not depend on it)
  double budget_s = 4 * 3600;  // wall time for everything; the plan fits the stages inside it
  // Each parameter's own spread in the stages that train under parameter error (the DAgger
  // stage's spread rounds, the ES stage's second part), where wider than their `spread`
  // (env::EnvOptions::field_spread, model::param_fields order): recipe/spread.h makes it from
  // rdip identify's report. All 0: their `spread` for every parameter.
  std::array<double, 19> field_spread{};
  // A policy to start from instead of training one (a rig near Table 2: the shipped policy):
  // the TQC stage is skipped and it is the DAgger stage's teacher.
  std::string init_from;
  // Written as out_dir/make_policy.args when a new run claims its directory, before anything
  // else (the rdip command's options, which it compares on --resume); empty: none.
  std::string saved_options;
  Bar bar;
  TqcStage tqc;
  DaggerStage dagger;
  PlannerStage planner;
  EsStage es;

  std::vector<std::string> validate() const;  // every problem, naming the field
};

}  // namespace rdip::recipe
