// The budget's plan: how long each stage after the TQC stage is expected to take at its size,
// so that the TQC stage (the one whose length is open) ends in time for them. The rates are
// this 2-core machine's (sessions 6 and 10 of docs/training.md; docs/benchmarks.md,
// "make-policy", has the first runs'); a machine twice as fast only leaves more of the budget to
// the TQC stage.
#pragma once

#include "recipe/options.h"
#include "recipe/state.h"

namespace rdip::recipe {

struct Rates {
  double labels_per_s = 40'000;        // DAgger labels, one thread (the deployed teacher, paired runs)
  double fit_samples_per_s = 150'000;  // DAgger fit: labels x epochs per second, one thread
  double agent_steps_per_s = 600'000;  // ES and evaluation: agent steps (10 model steps + the actor), one thread
  double score_s = 4.0;                // one candidate's score (recipe/candidate.h) at the default bar
};

// Expected wall time of a stage at its options' size (0 for kTqc, whose length is the budget's
// rest, and for kDone).
double expected_seconds(Stage s, const RecipeOptions& o, const Rates& r = {});

// When (in the run's elapsed seconds) stage `s` must end so that the stages after it fit in the
// budget; the TQC stage gets at least a quarter of the budget whatever the others expect.
double stage_deadline(Stage s, const RecipeOptions& o, const Rates& r = {});

}  // namespace rdip::recipe
