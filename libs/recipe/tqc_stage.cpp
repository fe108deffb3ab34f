// Stage 1: TQC from scratch with the deployed controller in the loop (recipe/options.h,
// TqcStage). The run is a trainer::LocalTrainer run in out_dir/tqc (its checkpoints resume it
// exactly); a candidate is exported every candidate_every transitions, at fixed step counts, so
// that a resumed run makes the same candidates. The teacher of the DAgger stage is the best
// candidate by the deployed controller's cells, then its reward.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "core/format.h"
#include "recipe/stages.h"
#include "trainer/local_trainer.h"

namespace rdip::recipe {

namespace {

namespace fs = std::filesystem;

const Candidate* best_teacher(const std::vector<Candidate>& cs, const TqcStage& t) {
  const Candidate* best = nullptr;
  for (const Candidate& c : cs) {
    if (c.stage != "tqc") continue;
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

trainer::TrainConfig tqc_config(const Context& c) {
  const TqcStage& t = c.o.tqc;
  trainer::TrainConfig cfg;
  cfg.env = training_env(c.o, c.o.seed);
  cfg.env.start.at_equilibrium = t.start_at_equilibrium;
  cfg.env.start.at_target = t.start_at_target;
  cfg.env.episode_steps = t.episode_steps;
  cfg.tqc.seed = c.o.seed;
  cfg.num_envs = t.envs;
  cfg.total_steps = t.steps;
  cfg.learning_starts = t.learning_starts;
  cfg.updates_per_step = t.updates_per_step;
  cfg.replay_capacity = t.buffer;
  cfg.run_dir = c.path("tqc");
  cfg.lqr_catch = true;
  cfg.catch_options.catch_level = t.catch_level;
  cfg.catch_options.lqr_model = c.o.params;
  cfg.keep_policies = false;  // the candidates are the stage's kept policies
  cfg.checkpoint_every_s = t.checkpoint_every_s;
  cfg.progress_every_s = 5;
  cfg.candidate_every = t.candidate_every;
  return cfg;
}

}  // namespace

Status run_tqc(Context& c) {
  const TqcStage& t = c.o.tqc;
  auto teacher_found = [&] {
    const Candidate* b = best_teacher(c.candidates, t);
    return b && b->score.teacher_shortfall(t.teacher_cell, t.teacher_reward) == 0;
  };
  bool finished = teacher_found();  // a candidate made before a stop already met it
  std::string why = finished ? "a candidate met the teacher's bar" : "";
  if (!finished) {
    const trainer::TrainConfig cfg = tqc_config(c);
    const bool resume = fs::exists(fs::path(cfg.run_dir) / "agent.ckpt");
    const Candidate* last = nullptr;
    for (const Candidate& k : c.candidates)
      if (k.stage == "tqc" && (!last || k.id > last->id)) last = &k;
    if (resume && last && last->id >= t.steps) {
      finished = true, why = "all transitions done";
    } else {
      auto created = trainer::LocalTrainer::create(cfg, resume);
      if (!created) return Error{"tqc: " + created.message()};
      trainer::LocalTrainer& tr = *created;
      std::atomic<bool> done{false}, cut{false};
      Status failed;
      // Stops and the deadline reach the trainer within 0.1 s (it checks its flag every step).
      std::thread watcher([&] {
        while (!done.load()) {
          if (c.stop.load()) tr.stop();
          if (c.past_deadline()) cut = true, tr.stop();
          std::this_thread::sleep_for(std::chrono::milliseconds(100));
        }
      });
      trainer::ProgressRow last_row;
      auto on_row = [&](const trainer::ProgressRow& r) {
        last_row = r;
        Progress p;
        p.stage = Stage::kTqc;
        p.fraction = static_cast<double>(r.steps) / static_cast<double>(t.steps);
        char units[96], detail[160];
        std::snprintf(units, sizeof units, "transitions %.2fM of %.2fM", r.steps / 1e6, t.steps / 1e6);
        std::snprintf(detail, sizeof detail, "updates %lld (%.0f/s), mean return %s", static_cast<long long>(r.updates),
                      r.updates_per_s, std::isfinite(r.mean_return) ? format_number(r.mean_return, 4).c_str()
                                                                    : "(no episode finished yet)");
        p.units = units, p.detail = detail;
        p.eta_s = r.steps_per_s > 0 ? (t.steps - r.steps) / r.steps_per_s : NAN;
        c.progress(p);
      };
      auto on_candidate = [&](const policy::Policy& policy, std::int64_t steps, std::int64_t) {
        policy::Policy copy = policy;
        char file[64];
        std::snprintf(file, sizeof file, "tqc/candidate-%011lld.rdpol", static_cast<long long>(steps));
        auto added = c.add_candidate("tqc", steps, file, copy);
        if (!added) {
          failed = Error{"tqc: candidate at " + std::to_string(steps) + " transitions: " + added.message()};
          return true;
        }
        return teacher_found();
      };
      auto summary = tr.run(on_row, on_candidate);
      done = true;
      watcher.join();
      if (!summary) return Error{"tqc: " + summary.message()};
      if (!failed) return failed;
      if (teacher_found()) {
        finished = true, why = "a candidate met the teacher's bar";
      } else if (!summary->stopped_early) {
        finished = true, why = "all transitions done";
      } else if (cut.load() && !c.stop.load()) {
        finished = true, why = "the budget's share for it was spent";
      }
    }
  }
  if (!finished) return c.save();  // stopped: resumed later from the trainer's checkpoint
  const Candidate* teacher = best_teacher(c.candidates, t);
  if (!teacher) return Error{"tqc: the stage ended before its first candidate (" + why + ")"};
  c.log("tqc: done (" + why + "); the teacher: " + teacher->file + " (" + teacher->score.line() + ")");
  c.state.teacher = teacher->file;
  c.state.stage = Stage::kDagger;
  return c.save();
}

}  // namespace rdip::recipe
