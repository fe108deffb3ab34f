// What a make-policy run keeps in its directory to resume where it stopped: the stage it is in
// and how far (recipe.state), and every candidate measured so far with its score
// (candidates.csv). Each stage's own state is its own files (the TQC run's checkpoints, the
// DAgger rounds' labels and students, the ES optimiser's state), written before the recipe
// state that points past them, so that a stop at any moment resumes to the same result.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/result.h"
#include "recipe/candidate.h"

namespace rdip::recipe {

enum class Stage { kTqc = 0, kDagger = 1, kPlanner = 2, kEs = 3, kReport = 4, kDone = 5 };
const char* stage_name(Stage s);  // "tqc", "dagger", "planner", "es", "report", "done"
constexpr int kStages = 5;        // the stages a run goes through (done is none)

struct RecipeState {
  Stage stage = Stage::kTqc;
  double elapsed_s = 0;          // the run's wall time so far, over every session of it
  std::string teacher;           // the DAgger stage's teacher (a file in the run directory)
  int dagger_rounds = 0;         // DAgger rounds done
  int planner_rounds = 0;        // planner rounds done
  int es_part = 0;               // ES parts done (0, 1: nominal done, 2: with spread done, 3... the extra rounds')
  bool budget_spent = false;     // the whole budget was spent
  // Each stage's wall time so far, over every session (tqc, dagger, planner, es, report): its
  // share of the run's time. A state written before they were kept gives its elapsed time to its
  // stage; one written before the planner stage existed has it at 0 (and, when past the DAgger
  // stage, no planner rounds to run).
  std::array<double, kStages> stage_s{};

  std::string text() const;  // "key value" lines
  static Result<RecipeState> parse(const std::string& text, const std::string& source);
};

struct Candidate {
  std::string stage;        // the stage that made it
  std::int64_t id = 0;      // its place in that stage: transitions, round, iteration
  std::string file;         // relative to the run directory
  double wall_s = 0;        // the run's elapsed time when it was measured
  Score score;
};

// A TQC learner's candidate: stage "tqc" (the first learner) or "tqc-K".
inline bool from_tqc(const Candidate& c) { return c.stage == "tqc" || c.stage.rfind("tqc-", 0) == 0; }

std::string candidates_csv(const std::vector<Candidate>& c);
Result<std::vector<Candidate>> parse_candidates(const std::string& text, const std::string& source);

// The best of `c` by the bar (recipe/candidate.h's `better`), or null when empty; with `stage`,
// among that stage's only.
const Candidate* best_candidate(const std::vector<Candidate>& c, const Bar& bar, const std::string& stage = "");

}  // namespace rdip::recipe
