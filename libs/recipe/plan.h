// The budget's plan: how long each stage after the TQC stage is expected to take at its size,
// so that the TQC stage (the one whose length is open) ends in time for them. The rates are
// this 2-core machine's (below); a machine twice as fast only leaves more of the budget to the
// TQC stage.
#pragma once

#include "recipe/options.h"
#include "recipe/state.h"

namespace rdip::recipe {

// Measured in session 17 at load 2.8 (two TQC runs beside): 200 000 labels of a TQC candidate's
// deployed controller in 1.72 s (rdip-lab demos --teacher deployed --lqr-catch, 500-step episodes),
// 5 epochs of distillation on them in 4.0 s, 4 ES iterations (16 pairs x 32 episodes of 6 s)
// and two validations of 400 episodes in 4.0 s on --threads 2, a candidate's score in 3.2 s;
// each rounded toward the slower.
struct Rates {
  double labels_per_s = 100'000;       // DAgger labels, one thread (the deployed teacher, paired runs)
  double fit_samples_per_s = 200'000;  // DAgger fit: labels x epochs per second, one thread
  // Planner labels (fresh MPPI plans, 64 samples over 100 steps, the deployed student acting),
  // one thread: 75 000 in 514 s beside a TQC run and builds (session 19).
  double planner_labels_per_s = 140;
  double agent_steps_per_s = 450'000;  // ES and evaluation: agent steps (10 model steps + the actor), one thread
  double score_s = 4.0;                // one candidate's score (recipe/candidate.h) at the default bar
};

// Expected wall time of a stage at its options' size (0 for kTqc, whose length is the budget's
// rest, and for kDone).
double expected_seconds(Stage s, const RecipeOptions& o, const Rates& r = {});

// When (in the run's elapsed seconds) stage `s` must end so that the stages after it fit in the
// budget; the TQC stage gets at least a quarter of the budget whatever the others expect.
double stage_deadline(Stage s, const RecipeOptions& o, const Rates& r = {});

}  // namespace rdip::recipe
