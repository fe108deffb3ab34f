// Stage 1: TQC from scratch with the deployed controller in the loop (recipe/options.h,
// TqcStage). The run is a trainer::LocalTrainer run in out_dir/tqc (its checkpoints resume it
// exactly); a candidate is exported every candidate_every transitions, at fixed step counts, so
// that a resumed run makes the same candidates. The teacher of the DAgger stage is the best
// candidate by the deployed controller's cells, then its reward.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <thread>
#include <vector>

#include "core/format.h"
#include "recipe/stages.h"
#include "recipe/tqc_runner.h"
#include "trainer/local_trainer.h"

namespace rdip::recipe {

namespace {

namespace fs = std::filesystem;

// Learner k's candidates are stage "tqc" (k = 0) or "tqc-K" (from_tqc); its run is in out_dir/tqc or tqc-K.
std::string learner_name(int k) { return k == 0 ? "tqc" : "tqc-" + std::to_string(k); }

// The first transition count at which a candidate met the teacher's bar (0: none yet). With
// several learners the stage ends there: every learner runs to it, and their candidates after
// it do not count (which learner got there first depends on timing, the result must not).
std::int64_t teacher_step(const std::vector<Candidate>& cs, const TqcStage& t) {
  std::int64_t x = 0;
  for (const Candidate& c : cs)
    if (from_tqc(c) && c.score.teacher_shortfall(t.teacher_cell, t.teacher_reward) == 0 && (x == 0 || c.id < x)) x = c.id;
  return x;
}

// The best teacher among the candidates up to `up_to` transitions (0: all): by the deployed
// controller's cells and reward, then its reward.
const Candidate* best_teacher(const std::vector<Candidate>& cs, const TqcStage& t, std::int64_t up_to) {
  const Candidate* best = nullptr;
  for (const Candidate& c : cs) {
    if (!from_tqc(c) || (up_to > 0 && c.id > up_to)) continue;
    if (!best) {
      best = &c;
      continue;
    }
    const double a = c.score.teacher_shortfall(t.teacher_cell, t.teacher_reward),
                 b = best->score.teacher_shortfall(t.teacher_cell, t.teacher_reward);
    if (a < b || (a == b && c.score.deployed_reward > best->score.deployed_reward)) best = &c;
  }
  return best;
}

trainer::TrainConfig tqc_config(const Context& c, int k) { return tqc_stage_config(c.o, k, c.path(learner_name(k))); }

struct LearnerEnd {
  Status status;
  bool done = false;  // reached the teacher's step or all its transitions
  bool cut = false;   // by the deadline
  std::int64_t steps = 0;
};

// Learner k from where its run stopped to the stage's end for it (its transitions, the
// teacher's step, a stop or the deadline).
LearnerEnd run_learner(Context& c, int k, std::vector<std::atomic<std::int64_t>>& steps) {
  const TqcStage& t = c.o.tqc;
  const std::string name = learner_name(k);
  LearnerEnd end;
  std::int64_t last = 0;
  {
    std::lock_guard<std::mutex> lock(c.mutex);
    for (const Candidate& x : c.candidates)
      if (x.stage == name) last = std::max(last, x.id);
    const std::int64_t found = teacher_step(c.candidates, t);
    if (last >= t.steps || (found > 0 && last >= found)) return end.done = true, end;
  }
  const trainer::TrainConfig cfg = tqc_config(c, k);
  std::error_code ec;
  const bool resume = fs::exists(fs::path(cfg.run_dir) / "agent.ckpt", ec);
  // Stopped (or killed) before its first checkpoint: it starts again (its candidates are remade
  // the same and replace theirs).
  if (!resume) fs::remove_all(cfg.run_dir, ec);
  std::atomic<bool> running{true}, halt{false}, cut{false};
  // Stops and the deadline reach the runner within 0.1 s.
  std::thread watcher([&] {
    while (running.load()) {
      if (c.stop.load()) halt = true;
      if (c.past_deadline()) cut = true, halt = true;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  });
  auto on_row = [&](const trainer::ProgressRow& r) {
    steps[static_cast<std::size_t>(k)] = r.steps;
    if (k != 0) return;  // the first learner speaks for the stage
    Progress p;
    p.stage = Stage::kTqc;
    // The stage ends at its transitions or its deadline, whichever comes first.
    const double elapsed = c.elapsed();
    p.fraction = std::max(static_cast<double>(r.steps) / static_cast<double>(t.steps), elapsed / c.deadline_s);
    char units[96], detail[200];
    std::snprintf(units, sizeof units, "transitions %.2fM of %.2fM", r.steps / 1e6, t.steps / 1e6);
    std::snprintf(detail, sizeof detail, "updates %lld (%.0f/s), mean return %s", static_cast<long long>(r.updates),
                  r.updates_per_s, std::isfinite(r.mean_return) ? format_number(r.mean_return, 4).c_str()
                                                                : "(no episode finished yet)");
    p.units = units, p.detail = detail;
    for (std::size_t j = 1; j < steps.size(); ++j)
      p.detail += "; learner " + std::to_string(j + 1) + " at " + format_number(steps[j] / 1e6, 3) + "M";
    p.eta_s = std::min(r.steps_per_s > 0 ? (t.steps - r.steps) / r.steps_per_s : INFINITY, c.deadline_s - elapsed);
    std::lock_guard<std::mutex> lock(c.mutex);
    c.progress(p);
  };
  // A candidate that cannot be scored ends the run without a checkpoint: a resume makes it again.
  auto on_candidate = [&](const policy::Policy& policy, std::int64_t at, std::int64_t) -> Result<bool> {
    {  // scored before (a runner that hands over again what it made before a stop): kept
      std::lock_guard<std::mutex> lock(c.mutex);
      for (const Candidate& x : c.candidates)
        if (x.stage == name && x.id == at) {
          const std::int64_t found = teacher_step(c.candidates, t);
          return found > 0 && at >= found;
        }
    }
    policy::Policy copy = policy;
    char file[64];
    std::snprintf(file, sizeof file, "%s/candidate-%011lld.rdpol", name.c_str(), static_cast<long long>(at));
    auto added = c.add_candidate(name, at, file, copy);
    if (!added) return Error{"candidate at " + std::to_string(at) + " transitions: " + added.message()};
    std::lock_guard<std::mutex> lock(c.mutex);
    const std::int64_t found = teacher_step(c.candidates, t);
    return found > 0 && at >= found;
  };
  const TqcRunner& runner = c.tqc_runner ? c.tqc_runner : TqcRunner(run_tqc_locally);
  auto summary = runner(cfg, resume, on_row, on_candidate, halt);
  running = false;
  watcher.join();
  if (!summary) return end.status = Error{name + ": " + summary.message()}, end;
  std::lock_guard<std::mutex> lock(c.mutex);
  const std::int64_t found = teacher_step(c.candidates, t);
  end.done = !summary->stopped_early || (found > 0 && summary->steps >= found);
  end.cut = cut.load() && !c.stop.load();
  end.steps = summary->steps;
  return end;
}

}  // namespace

trainer::TrainConfig tqc_stage_config(const RecipeOptions& o, int k, const std::string& run_dir) {
  const TqcStage& t = o.tqc;
  trainer::TrainConfig cfg;
  const std::uint64_t seed = o.seed + 1000 * static_cast<std::uint64_t>(k);
  cfg.env = training_env(o, seed);
  cfg.env.start.at_equilibrium = t.start_at_equilibrium;
  cfg.env.start.at_target = t.start_at_target;
  cfg.env.episode_steps = t.episode_steps;
  cfg.tqc.seed = seed;
  cfg.num_envs = t.envs;
  cfg.total_steps = t.steps;
  cfg.learning_starts = t.learning_starts;
  cfg.updates_per_step = t.updates_per_step;
  cfg.replay_capacity = t.buffer;
  cfg.run_dir = run_dir;
  cfg.lqr_catch = true;
  cfg.catch_options.catch_level = t.catch_level;
  cfg.catch_options.lqr_model = o.params;
  cfg.keep_policies = false;  // the candidates are the stage's kept policies
  cfg.checkpoint_every_s = t.checkpoint_every_s;
  cfg.progress_every_s = 5;
  cfg.candidate_every = t.candidate_every;
  // The run's threads shared among its learners: one learner updates on both cores (the same
  // bits as on one).
  cfg.update_threads = std::max(1, o.threads / std::max(1, t.learners));
  return cfg;
}

Status run_tqc(Context& c) {
  const TqcStage& t = c.o.tqc;
  const int n = t.learners;
  std::vector<std::atomic<std::int64_t>> steps(static_cast<std::size_t>(n));
  std::vector<LearnerEnd> ends(static_cast<std::size_t>(n));
  std::vector<std::thread> pool;
  for (int k = 1; k < n; ++k) pool.emplace_back([&, k] { ends[static_cast<std::size_t>(k)] = run_learner(c, k, steps); });
  ends[0] = run_learner(c, 0, steps);
  for (auto& th : pool) th.join();
  bool all_done = true, any_cut = false;
  for (const LearnerEnd& e : ends) {
    if (!e.status) return Error{"tqc: " + e.status.message()};
    all_done = all_done && e.done;
    any_cut = any_cut || e.cut;
  }
  const std::int64_t found = teacher_step(c.candidates, t);
  std::string why;
  if (all_done)
    why = found > 0 ? "a candidate met the teacher's bar" : "all transitions done";
  else if (any_cut && !c.stop.load())
    why = "the budget's share for it was spent";
  else
    return c.save();  // stopped: resumed later from the trainers' checkpoints
  if (found > 0)  // past the teacher's step: which learner got how far depends on timing
    c.candidates.erase(std::remove_if(c.candidates.begin(), c.candidates.end(),
                                      [&](const Candidate& x) { return from_tqc(x) && x.id > found; }),
                       c.candidates.end());
  if (!best_teacher(c.candidates, t, found)) {
    // The budget cut it before its first candidate: the first learner's policy as it stands
    // (policy.rdpol, written at its last checkpoint) is the only one there is.
    auto p = policy::Policy::load(c.path("tqc/policy.rdpol"));
    if (!p) return Error{"tqc: the stage ended before its first candidate (" + why + "): " + p.message()};
    auto added = c.add_candidate("tqc", ends[0].steps, "tqc/candidate-last.rdpol", *p);
    if (!added) return Error{"tqc: " + added.message()};
  }
  const Candidate* teacher = best_teacher(c.candidates, t, found);
  c.log("tqc: done (" + why + "); the teacher: " + teacher->file + " (" + teacher->score.line() + ")");
  c.state.teacher = teacher->file;
  c.state.stage = Stage::kDagger;
  return c.save();
}

}  // namespace rdip::recipe
