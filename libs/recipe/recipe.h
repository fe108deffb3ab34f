// Making a policy for a rig (issue 28): from the plant's parameters to a deployable policy, in
// stages that each make candidates; every candidate is measured against the bar on the plant's
// parameters (recipe/candidate.h), and the best of all of them is the result, never simply the
// last one. The stages, in order (recipe/options.h says what each does and which runs of
// docs/training.md it follows):
//   tqc     TQC from scratch with the deployed controller in the loop (skipped with init_from)
//   dagger  the catch distilled into the policy alone (DAgger on the deployed controller)
//   es      evolution strategies on the policy alone's return, then with parameter spread
//   report  the best candidate in out_dir/policy.rdpol and its evaluation on the report's seed
// A run directory holds everything (recipe/state.h); run(resume = true) continues a stopped run
// at the stage and step where it stopped, to the same result as a run never stopped (the one
// exception: a stage the budget cut ends where the clock said). The budget (wall time over the
// whole run, all sessions) is planned: each stage gets what is left less what the stages after
// it are expected to need (recipe/plan.h), and at the end the best candidate is written whether
// or not it meets the bar.
// Thread-safety: run() on one thread; `stop` may be set from any thread or a signal handler.
#pragma once

#include <atomic>
#include <functional>
#include <optional>
#include <string>

#include "core/result.h"
#include "recipe/candidate.h"
#include "recipe/options.h"
#include "recipe/report.h"
#include "recipe/state.h"
#include "recipe/tqc_runner.h"

namespace rdip::recipe {

// What a user watching the run sees (the command's progress line, and out_dir/status.txt for
// `rdip monitor` in another terminal).
struct Progress {
  Stage stage = Stage::kTqc;
  double fraction = 0;       // of the stage, 0..1
  std::string units;         // what the stage counts: "transitions 1.2M of 8M", "round 3 of 14"
  double elapsed_s = 0;      // the run's wall time so far
  double eta_s = 0;          // the stage's expected remaining wall time (NaN: unknown)
  double budget_s = 0;
  std::string detail;        // the stage's own figures (updates/s, mean return, fit error)
  std::optional<Candidate> latest, best;
};

struct RunSummary {
  Candidate best;           // what out_dir/policy.rdpol is
  FinalReport report;       // its evaluation on the report's seed (for out_dir/report)
  bool meets_bar = false;   // the report's figures against the bar
  bool budget_spent = false;
  bool stopped = false;     // by `stop`: the run can be resumed
  double elapsed_s = 0;
};

// A policy to start from (RecipeOptions::init_from): it must be in the recipe's observation.
// Errors: unreadable, or another observation or action form (naming the file).
Result<policy::Policy> load_start_policy(const std::string& path);

// Errors: invalid options (every problem), a directory that is not empty (new) or holds no run
// or another plant's parameters (resume; the caller compares its other options, e.g. with
// saved_options), a stage that failed (its message); a stop is no error. `tqc_runner` runs the
// TQC stage's learner (recipe/tqc_runner.h; empty: in this process).
Result<RunSummary> run(const RecipeOptions& options, bool resume, const std::atomic<bool>& stop,
                       const std::function<void(const Progress&)>& on_progress = {},
                       const std::function<void(const std::string&)>& log = {}, const TqcRunner& tqc_runner = {});

}  // namespace rdip::recipe
