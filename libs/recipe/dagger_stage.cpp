// Stage 2: the catch distilled into the policy by DAgger (recipe/options.h, DaggerStage; the
// recipe of scripts/distill_catch.sh). Round r: the deployed controller of the teacher (the
// stage-1 candidate, with the LQR catch designed on the plant) labels the states its student
// reaches alone (round 0: its own states), in out_dir/dagger/labels-RR-M.bin, and the student is
// fitted to every label so far, in dagger/student-RR.rdpol, a candidate. A round's labels are
// made in two halves on their own seeds, side by side when threads allow (the result is the
// same for any thread count). A stop inside a round redoes that round on resume.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "mpc/teacher.h"
#include "recipe/stages.h"

namespace rdip::recipe {

namespace {

namespace fs = std::filesystem;

constexpr int kParts = 2;  // halves of a round's labels, each on its own seed

struct StartMix {
  double at_equilibrium = 0.5, at_target = 0, target_rate = 0.5, spread = 0;
};

// The starts of round r: half at rest near an equilibrium; from robust_from on also starts near
// the target at rates up to 6 rad/s (the evaluator's recovery impulses are 4 and 6) and episodes
// with the parameters off by up to +-spread (session 6's v rounds).
std::vector<StartMix> mixes(const DaggerStage& d, int r) {
  std::vector<StartMix> m = {StartMix{}};
  if (r >= d.robust_from) {
    m.push_back({0.3, 0.4, 6.0, 0});
    m.push_back({0.5, 0, 0.5, d.spread});
  }
  return m;
}

// Round r's fit of n labels; blocks of 1000 consecutive labels held out (an episode's labels
// are alike), fewer when there are under 20 000 labels (a small run).
tqc::DistillOptions fit_options(const DaggerStage& d, int r, std::size_t n, std::uint64_t seed) {
  tqc::DistillOptions f;
  f.seed = seed * 1000 + static_cast<std::uint64_t>(r);
  f.holdout_block = static_cast<int>(std::clamp<std::size_t>(n / 20, 1, 1000));
  if (r < d.fast_rounds) {
    f.epochs = r == 0 ? 30 : 20;
    f.lr = 3e-4;
  } else {  // gentler, kept at the last epoch: closer near the equilibria (docs/training.md, session 6)
    f.epochs = 8;
    f.lr = 3e-5;
    f.batch_size = 512;
    f.keep_best = false;
  }
  return f;
}

std::string round_file(const char* what, int r, int m = -1) {
  char name[64];
  if (m < 0)
    std::snprintf(name, sizeof name, "dagger/%s-%02d.rdpol", what, r);
  else
    std::snprintf(name, sizeof name, "dagger/%s-%02d-%d.bin", what, r, m);
  return name;
}

// The labels of round r's start mix m: the deployed controller of `teacher` labels (r = 0: acting
// itself; else the student acts).
Result<trainer::Demos> make_labels(const Context& c, const policy::Policy& teacher, const policy::Policy* student,
                                   int r, int m, const StartMix& mix) {
  const DaggerStage& d = c.o.dagger;
  std::vector<trainer::Demos> parts(kParts);
  auto label = [&](int k) -> Status {
    mpc::TeacherOptions t;
    t.kind = mpc::TeacherKind::kDeployed;
    t.env = training_env(c.o, 5'000'001 + c.o.seed * 100'003 + 1000 * r + 100 * m + 10 * k);
    t.env.episode_steps = d.episode_steps;
    t.env.start.at_equilibrium = mix.at_equilibrium;
    t.env.start.at_target = mix.at_target;
    t.env.start.target_rate = mix.target_rate;
    t.env.param_spread = mix.spread;
    if (mix.spread > 0) t.env.field_spread = c.o.field_spread;  // wider where identification was unsure
    t.lqr_catch = true;
    t.catch_options.catch_level = c.o.tqc.catch_level;
    t.catch_options.lqr_model = c.o.params;
    t.steps = d.labels / kParts + (k < d.labels % kParts ? 1 : 0);
    policy::Policy p = teacher;
    std::optional<policy::Policy> s;
    if (student) s = *student;
    auto done = mpc::teach(p, t, parts[static_cast<std::size_t>(k)], c.stop, {}, s ? &*s : nullptr);
    if (!done) return Error{done.message()};
    return {};
  };
  if (auto s = side_by_side(kParts, c.o.threads, label); !s) return Error{s.message()};
  trainer::Demos all = parts[0];
  for (int k = 1; k < kParts; ++k) trainer::append_demos(all, parts[k]);
  all.labels_only = student != nullptr;
  return all;
}

}  // namespace

Result<bool> fit_round(Context& c, const std::string& stage, int r, const std::string& file, const std::string& what,
                       const trainer::Demos& labels, const tqc::DistillOptions& f, policy::Policy& student) {
  policy::Policy next = student;
  tqc::DistillOptions fo = f;  // a small run: minibatches no larger than what the fit trains on
  fo.batch_size = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(fo.batch_size), std::max<std::size_t>(1, labels.size() * 8 / 10)));
  auto fit = tqc::distill(next, labels.obs.data(), labels.label.data(), labels.size(), fo, &c.stop);
  if (!fit) return Error{fit.message()};
  if (c.stop.load()) return false;
  const tqc::DistillEpoch& kept = fit->epochs[static_cast<std::size_t>(f.keep_best ? fit->best_epoch : fit->epochs.size() - 1)];
  char note[256];
  std::snprintf(note, sizeof note, "rdip make-policy: %s, %zu labels, held-out error %.4g", what.c_str(), labels.size(),
                kept.holdout_mse);
  next.set_notes(note);
  auto added = c.add_candidate(stage, r, file, next);
  if (!added) return Error{added.message()};
  student = next;
  return true;
}

Status run_dagger(Context& c) {
  const DaggerStage& d = c.o.dagger;
  auto teacher = policy::Policy::load(c.path(c.state.teacher));
  if (!teacher) return Error{"dagger: the teacher: " + teacher.message()};
  trainer::Demos labels;  // every round's so far: obs and label are what the fit reads
  policy::Policy student = *teacher;
  for (int r = 0; r < c.state.dagger_rounds; ++r) {
    for (std::size_t m = 0; m < mixes(d, r).size(); ++m) {
      auto l = trainer::load_demos(c.path(round_file("labels", r, static_cast<int>(m))));
      if (!l) return Error{"dagger: " + l.message()};
      trainer::append_demos(labels, *l);
    }
  }
  if (c.state.dagger_rounds > 0) {
    auto s = policy::Policy::load(c.path(round_file("student", c.state.dagger_rounds - 1)));
    if (!s) return Error{"dagger: " + s.message()};
    student = *s;
  }
  std::error_code ec;
  fs::create_directories(c.path("dagger"), ec);
  if (ec) return Error{"dagger: cannot create " + c.path("dagger") + ": " + ec.message()};
  const auto session_start = std::chrono::steady_clock::now();
  const int first = c.state.dagger_rounds;
  std::string why = "all rounds done";
  for (int r = first; r < d.rounds; ++r) {
    if (c.stop.load()) return c.save();
    if (c.past_deadline()) {
      why = "the budget's share for it was spent";
      break;
    }
    Progress p;
    p.stage = Stage::kDagger;
    p.fraction = static_cast<double>(r) / d.rounds;
    p.units = "round " + std::to_string(r + 1) + " of " + std::to_string(d.rounds);
    const double per_round = r > first ? std::chrono::duration<double>(std::chrono::steady_clock::now() - session_start).count() / (r - first) : NAN;
    p.eta_s = per_round * (d.rounds - r);
    p.detail = "labelling";
    c.progress(p);
    const std::vector<StartMix> ms = mixes(d, r);
    for (std::size_t m = 0; m < ms.size(); ++m) {
      auto l = make_labels(c, *teacher, r == 0 ? nullptr : &student, r, static_cast<int>(m), ms[m]);
      if (!l) return Error{"dagger: round " + std::to_string(r) + ": " + l.message()};
      if (c.stop.load()) return c.save();
      if (auto s = trainer::save_demos(c.path(round_file("labels", r, static_cast<int>(m))), *l); !s)
        return Error{"dagger: " + s.message()};
      trainer::append_demos(labels, *l);
    }
    p.detail = "fitting " + std::to_string(labels.size()) + " labels";
    c.progress(p);
    auto fitted = fit_round(c, "dagger", r, round_file("student", r), "DAgger round " + std::to_string(r) + " of the deployed controller",
                            labels, fit_options(d, r, labels.size(), c.o.seed), student);
    if (!fitted) return Error{"dagger: round " + std::to_string(r) + ": " + fitted.message()};
    if (!*fitted) return c.save();
    c.state.dagger_rounds = r + 1;
    if (auto s = c.save(); !s) return s;
  }
  c.log("dagger: done (" + why + ")");
  c.state.stage = Stage::kPlanner;
  return c.save();
}

}  // namespace rdip::recipe
