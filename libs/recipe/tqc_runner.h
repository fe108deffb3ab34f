// Where the TQC stage's learner runs. By default in this process (trainer::LocalTrainer: its
// checkpoints resume it exactly, its candidates come at exact step counts); a caller may run it
// elsewhere, e.g. on the training plane over DDS (`rdip make-policy --workers N`: the rdip
// command provides that runner, since libraries never see DDS). A runner trains `config` (a new
// run in config.run_dir, or resumes it), reports progress rows, hands over a candidate at or
// after every config.candidate_every transitions (at most once per multiple, named by it), and
// returns when the run is done, a candidate callback says stop (true) or fails, or `halt` is set
// (then with stopped_early, resumable).
#pragma once

#include <atomic>
#include <functional>

#include <string>

#include "core/result.h"
#include "recipe/options.h"
#include "trainer/local_trainer.h"

namespace rdip::recipe {

using TqcRunner = std::function<Result<trainer::TrainSummary>(
    const trainer::TrainConfig& config, bool resume, const std::function<void(const trainer::ProgressRow&)>& on_row,
    const trainer::LocalTrainer::CandidateFn& on_candidate, const std::atomic<bool>& halt)>;

// The training config of the TQC stage's learner k (0: the first; recipe/options.h, TqcStage)
// with its run in `run_dir`: what a runner is given.
trainer::TrainConfig tqc_stage_config(const RecipeOptions& options, int learner, const std::string& run_dir);

// The default: trainer::LocalTrainer in this process (`halt` reaches it within 0.1 s).
Result<trainer::TrainSummary> run_tqc_locally(const trainer::TrainConfig& config, bool resume,
                                              const std::function<void(const trainer::ProgressRow&)>& on_row,
                                              const trainer::LocalTrainer::CandidateFn& on_candidate,
                                              const std::atomic<bool>& halt);

}  // namespace rdip::recipe
