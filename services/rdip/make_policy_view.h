// What a person sees of a make-policy run: a progress line (the stage, a bar, its ETA, the run's
// time of its budget, the best candidate so far), redrawn in place on a terminal and printed
// every 30 s otherwise; every log line, with the run's elapsed time, on stdout and appended to
// OUT/make_policy.log; OUT/status.txt, the latest view whole (what `rdip monitor --run OUT`
// prints); and OUT/curve.png, the candidates' figures over the run's time (gnuplot).
#pragma once

#include <chrono>
#include <string>

#include "recipe/recipe.h"

namespace rdip::cli {

class View {
 public:
  View(const recipe::RecipeOptions& o, std::string who);
  void log(const std::string& line);
  void progress(const recipe::Progress& p);
  void finish();      // ends a line drawn in place
  // The last status.txt: the verdict, the candidate kept and its report's figures.
  void done(const std::string& verdict, const recipe::Candidate& best, const recipe::Score& report);
  void plot_curve();  // OUT/curve.png from OUT/candidates.csv and the TQC stage's progress

 private:
  const recipe::RecipeOptions& o_;
  std::string who_;
  bool tty_ = false, drawn_ = false;
  std::chrono::steady_clock::time_point last_draw_{}, last_print_{};
  double last_elapsed_ = 0;
  std::string pending_;  // log lines not yet in OUT/make_policy.log
};

}  // namespace rdip::cli
