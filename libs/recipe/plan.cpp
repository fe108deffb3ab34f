#include "recipe/plan.h"

#include <algorithm>

namespace rdip::recipe {

namespace {

// DAgger: each round labels (once, or three times from robust_from on) and fits all labels so
// far for its epochs (30, then 20 for the fast rounds, then 8).
double dagger_seconds(const RecipeOptions& o, const Rates& r) {
  const DaggerStage& d = o.dagger;
  double labels = 0, label_s = 0, fit_s = 0;
  for (int k = 0; k < d.rounds; ++k) {
    const double made = static_cast<double>(d.labels) * (k >= d.robust_from ? 3 : 1);
    labels += made;
    label_s += made / (r.labels_per_s * std::min(o.threads, 2));
    const int epochs = k == 0 ? 30 : k < d.fast_rounds ? 20 : 8;
    fit_s += labels * epochs / r.fit_samples_per_s;
  }
  return label_s + fit_s + d.rounds * r.score_s;
}

// The planner: each round labels (MPPI's samples x horizon rollouts per label) and fits its
// own labels for 8 epochs.
double planner_seconds(const RecipeOptions& o, const Rates& r) {
  const PlannerStage& p = o.planner;
  const double work = static_cast<double>(p.samples) * p.horizon / (64.0 * 100.0);  // relative to the rate's planner
  const double label_s = static_cast<double>(p.labels) * work / (r.planner_labels_per_s * std::min(o.threads, 2));
  const double fit_s = static_cast<double>(p.labels) * 8 / r.fit_samples_per_s;
  return p.rounds * (label_s + fit_s + r.score_s);
}

double es_seconds(const RecipeOptions& o, const Rates& r) {
  const EsStage& e = o.es;
  const double iterations = e.iterations + e.spread_iterations;
  const double steps = iterations * 2.0 * e.pairs * e.episodes * e.episode_steps +
                       iterations / e.validate_every * e.validate_episodes * 1000.0;
  return steps / (r.agent_steps_per_s * o.threads) + 2 * r.score_s;
}

// The final evaluation: both controllers, the matrix under six conditions and the reward.
double report_seconds(const RecipeOptions& o, const Rates& r) {
  const double trial_steps = 16.0 * o.bar.trials * 1000 * 6 + 8.0 * o.bar.trials * 800 * 6;
  return 2 * (trial_steps + o.bar.reward_episodes * 1000.0) / r.agent_steps_per_s + 1;
}

}  // namespace

double expected_seconds(Stage s, const RecipeOptions& o, const Rates& r) {
  switch (s) {
    case Stage::kDagger: return dagger_seconds(o, r);
    case Stage::kPlanner: return planner_seconds(o, r);
    case Stage::kEs: return es_seconds(o, r);
    case Stage::kReport: return report_seconds(o, r);
    default: return 0;
  }
}

double stage_deadline(Stage s, const RecipeOptions& o, const Rates& r) {
  double after = 0;
  for (int k = static_cast<int>(s) + 1; k < kStages; ++k) after += expected_seconds(static_cast<Stage>(k), o, r);
  const double deadline = o.budget_s - after;
  return s == Stage::kTqc ? std::max(deadline, 0.25 * o.budget_s) : deadline;
}

}  // namespace rdip::recipe
