// Stage 3: the MPPI planner as DAgger's expert (recipe/options.h, PlannerStage; the rounds of
// scripts/distill_planner.sh and scripts/distill_fresh.sh on the plant's model). Round r: the
// student deployed (with the LQR catch designed on the plant) acts on Eq. (15) episodes, the
// planner (the student as its prior, fresh plans) labels every state it visits, in
// out_dir/planner/labels-RR-K.bin (two halves on their own seeds, side by side when threads
// allow: the result is the same for any thread count), and the student is fitted to that round's
// labels, in planner/student-RR.rdpol, a candidate. Round 0's student is the best DAgger round's
// (or the teacher when there is none). A stop inside a round redoes that round on resume.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "mpc/teacher.h"
#include "recipe/stages.h"

namespace rdip::recipe {

namespace {

namespace fs = std::filesystem;

constexpr int kParts = 2;

std::string round_file(const char* what, int r, int k = -1) {
  char name[64];
  if (k < 0)
    std::snprintf(name, sizeof name, "planner/%s-%02d.rdpol", what, r);
  else
    std::snprintf(name, sizeof name, "planner/%s-%02d-%d.bin", what, r, k);
  return name;
}

// The fit of round r (scripts/distill_fresh.sh's: 8 epochs at lr 1e-4, batch 512, the last
// epoch; blocks of 400 consecutive labels held out, fewer for a small run).
tqc::DistillOptions fit_options(std::uint64_t seed, int r, std::size_t n) {
  tqc::DistillOptions f;
  f.epochs = 8;
  f.lr = 1e-4;
  f.keep_best = false;
  f.holdout_block = static_cast<int>(std::clamp<std::size_t>(n / 20, 1, 400));
  f.batch_size = 512;
  f.seed = seed * 1000 + 500 + static_cast<std::uint64_t>(r);
  return f;
}

// The stage's estimate of the time left, from its pace in this session.
struct Pace {
  std::chrono::steady_clock::time_point began = std::chrono::steady_clock::now();
  double fraction_began = 0;
  double eta_s(double fraction) const {
    const double spent = std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
    return fraction > fraction_began ? spent / (fraction - fraction_began) * (1 - fraction) : NAN;
  }
};

// Round r's labels of `student`, half k; `made` counts the transitions of both halves so far.
Status make_labels(Context& c, const policy::Policy& student, int r, int k, trainer::Demos& out,
                   std::atomic<std::int64_t>& made, const Pace& pace) {
  const PlannerStage& s = c.o.planner;
  mpc::TeacherOptions t;
  t.kind = mpc::TeacherKind::kPlanner;
  t.env = training_env(c.o, 6'000'001 + c.o.seed * 100'003 + 1000 * r + 10 * k);
  t.env.episode_steps = s.episode_steps;
  t.label_only = true;
  t.fresh_plans = true;
  t.lqr_catch = true;
  t.catch_options.catch_level = c.o.tqc.catch_level;
  t.catch_options.lqr_model = c.o.params;
  t.mppi.samples = s.samples;
  t.mppi.horizon = s.horizon;
  t.mppi.sigma = s.sigma;
  t.mppi.seed = t.env.seed ^ 0x6d707069;  // rdip-lab demos' planner seed
  t.steps = s.labels / kParts + (k < s.labels % kParts ? 1 : 0);
  policy::Policy p = student;
  std::int64_t mine = 0;
  auto on_episode = [&](const mpc::TeacherProgress& tp) {
    made += tp.steps - mine;
    mine = tp.steps;
    Progress pr;
    pr.stage = Stage::kPlanner;
    const double round_done = static_cast<double>(made.load()) / static_cast<double>(s.labels);
    pr.fraction = (r + 0.9 * round_done) / s.rounds;  // the fit is the last tenth of a round
    pr.units = "round " + std::to_string(r + 1) + " of " + std::to_string(s.rounds);
    pr.eta_s = pace.eta_s(pr.fraction);
    pr.detail = "labelling " + std::to_string(made.load()) + " of " + std::to_string(s.labels);
    std::lock_guard<std::mutex> lock(c.mutex);
    c.progress(pr);
  };
  auto done = mpc::teach(p, t, out, c.stop, on_episode);
  if (!done) return Error{done.message()};
  return {};
}

}  // namespace

Status run_planner(Context& c) {
  const PlannerStage& s = c.o.planner;
  std::string start_file = c.state.teacher;
  if (c.state.planner_rounds > 0)
    start_file = round_file("student", c.state.planner_rounds - 1);
  else if (const Candidate* d = c.best("dagger"))
    start_file = d->file;
  auto start = policy::Policy::load(c.path(start_file));
  if (!start) return Error{"planner: the student: " + start.message()};
  policy::Policy student = *start;
  std::error_code ec;
  fs::create_directories(c.path("planner"), ec);
  if (ec) return Error{"planner: cannot create " + c.path("planner") + ": " + ec.message()};
  std::string why = "all rounds done";
  const Pace pace{std::chrono::steady_clock::now(), static_cast<double>(c.state.planner_rounds) / std::max(1, s.rounds)};
  for (int r = c.state.planner_rounds; r < s.rounds; ++r) {
    if (c.stop.load()) return c.save();
    if (c.past_deadline()) {
      why = "the budget's share for it was spent";
      break;
    }
    std::vector<trainer::Demos> parts(kParts);
    std::atomic<std::int64_t> made{0};
    auto label = [&](int k) { return make_labels(c, student, r, k, parts[static_cast<std::size_t>(k)], made, pace); };
    if (auto st = side_by_side(kParts, c.o.threads, label); !st) return Error{"planner: round " + std::to_string(r) + ": " + st.message()};
    if (c.stop.load()) return c.save();
    trainer::Demos labels = parts[0];
    for (int k = 0; k < kParts; ++k) {
      if (auto st = trainer::save_demos(c.path(round_file("labels", r, k)), parts[static_cast<std::size_t>(k)]); !st)
        return Error{"planner: " + st.message()};
      if (k > 0) trainer::append_demos(labels, parts[static_cast<std::size_t>(k)]);
    }
    Progress pr;
    pr.stage = Stage::kPlanner;
    pr.fraction = (r + 0.9) / s.rounds;
    pr.units = "round " + std::to_string(r + 1) + " of " + std::to_string(s.rounds);
    pr.eta_s = pace.eta_s(pr.fraction);
    const std::size_t n = labels.size();
    pr.detail = "fitting " + std::to_string(n) + " labels";
    c.progress(pr);
    char what[128];
    std::snprintf(what, sizeof what, "planner round %d (fresh MPPI plans, %d samples over %d steps)", r, s.samples, s.horizon);
    auto fitted = fit_round(c, "planner", r, round_file("student", r), what, labels, fit_options(c.o.seed, r, n), student);
    if (!fitted) return Error{"planner: round " + std::to_string(r) + ": " + fitted.message()};
    if (!*fitted) return c.save();
    c.state.planner_rounds = r + 1;
    if (auto st = c.save(); !st) return st;
  }
  c.log("planner: done (" + why + ")");
  c.state.stage = Stage::kEs;
  return c.save();
}

}  // namespace rdip::recipe
