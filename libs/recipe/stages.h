// Inside the recipe: what every stage is given (the run's options, state, candidates, clock and
// budget), and the stages themselves. Each stage runs from where the state says it is to its
// end, the deadline or a stop; it saves the state whenever its own files are complete.
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include "core/result.h"
#include "env/options.h"
#include "policy/policy.h"
#include "recipe/recipe.h"
#include "recipe/tqc_runner.h"
#include "tqc/distill.h"
#include "trainer/demos.h"

namespace rdip::recipe {

struct Context {
  const RecipeOptions& o;
  RecipeState& state;
  std::vector<Candidate>& candidates;
  const std::atomic<bool>& stop;
  std::function<void(const Progress&)> on_progress;
  std::function<void(const std::string&)> log;
  double elapsed_before = 0;  // state.elapsed_s when this session started
  std::chrono::steady_clock::time_point started = std::chrono::steady_clock::now();
  double deadline_s = 0;      // the current stage's end in the run's elapsed time (plan.h)
  // Guards the candidates, the state and the progress between the TQC stage's learners
  // (add_candidate takes it; a learner's progress takes it around progress()).
  std::mutex mutex;

  double elapsed() const {
    return elapsed_before + std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  }
  bool past_deadline() const { return elapsed() >= deadline_s; }
  std::string path(const std::string& relative) const { return o.out_dir + "/" + relative; }
  // Writes recipe.state (with the elapsed time) and candidates.csv, each whole.
  Status save();
  // Scores `p` (saved as `file`, relative to the run directory, unless it is there already),
  // adds it to the candidates (replacing one of the same stage and id: a resumed stage that
  // remade it) and saves; logs its line. Takes `mutex` (not held by the caller) after scoring.
  Result<Candidate> add_candidate(const std::string& stage, std::int64_t id, const std::string& file,
                                  policy::Policy& p);
  const Candidate* best(const std::string& stage = "") const { return best_candidate(candidates, o.bar, stage); }
  // To on_progress, with the run's clock and best candidate; an event without units (a
  // candidate) keeps the stage's last figures.
  void progress(Progress p);
  Progress last{};  // the stage's last progress
  // The stage running, when it began (the run's elapsed time) and its time before this session:
  // save() keeps state.stage_s[stage] current.
  Stage stage = Stage::kTqc;
  double stage_began = 0, stage_spent_before = 0;
  TqcRunner tqc_runner;  // empty: run_tqc_locally
};

// The environment every stage trains in, on the plant's parameters: the recipe's observation
// (one-hot target, rates times 0.1), the rig's action scale, and the episodes' seed.
env::EnvOptions training_env(const RecipeOptions& o, std::uint64_t seed);

// job(0), ..., job(parts - 1), up to `threads` of them at once; the first error among them.
Status side_by_side(int parts, int threads, const std::function<Status(int)>& job);

// A round's fit (the DAgger and planner stages; in dagger_stage.cpp): `student` fitted to
// `labels` (minibatches of at most 8/10 of the labels: a small run), noted as "rdip make-policy: WHAT, N labels, held-out error E", saved as `file` and
// added as the candidate (stage, r). False when a stop came during the fit (`student` as it was).
Result<bool> fit_round(Context& c, const std::string& stage, int r, const std::string& file, const std::string& what,
                       const trainer::Demos& labels, const tqc::DistillOptions& f, policy::Policy& student);

// The stages (tqc_stage.cpp, dagger_stage.cpp, planner_stage.cpp, es_stage.cpp). Each returns an error only for a
// failure; a stop or the deadline ends it with its state saved.
Status run_tqc(Context& c);
Status run_dagger(Context& c);
Status run_planner(Context& c);
Status run_es(Context& c);

}  // namespace rdip::recipe
