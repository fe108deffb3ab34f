#include "recipe/recipe.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <thread>
#include <tuple>

#include "core/binary_io.h"
#include "core/format.h"
#include "model/params.h"
#include "recipe/plan.h"
#include "recipe/report.h"
#include "recipe/stages.h"

namespace rdip::recipe {

namespace {

namespace fs = std::filesystem;

constexpr const char* kStateFile = "recipe.state";
constexpr const char* kCandidatesFile = "candidates.csv";
constexpr const char* kArgsFile = "make_policy.args";
constexpr const char* kPlantFile = "plant.txt";

// The plant the run is for: its parameters and each one's spread where set.
std::string plant_text(const RecipeOptions& o) {
  std::string t = model::to_yaml(o.params);
  for (std::size_t k = 0; k < o.field_spread.size(); ++k)
    if (o.field_spread[k] > 0)
      t += "# spread " + std::string(model::param_fields()[k].name) + " " + format_number(o.field_spread[k], 17) + "\n";
  return t;
}

Result<std::string> read_text(const std::string& path) {
  auto bytes = read_file(path);  // core/binary_io.h
  if (!bytes) return Error{bytes.message()};
  return std::string(bytes->begin(), bytes->end());
}

}  // namespace

Result<policy::Policy> load_start_policy(const std::string& path) {
  auto p = policy::Policy::load(path);
  if (!p) return Error{p.message()};
  const policy::PolicyInfo& i = p->info();
  if (i.ep_encoding != policy::EpEncoding::kOneHot || i.rate_scale != 0.1f || p->obs_size() != 13 || p->act_size() != 1)
    return Error{path + " is not in the recipe's observation (one-hot target, rates times 0.1, 13 inputs, 1 output)"};
  return p;
}

env::EnvOptions training_env(const RecipeOptions& o, std::uint64_t seed) {
  env::EnvOptions e;
  e.params = o.params;
  e.ep_encoding = policy::EpEncoding::kOneHot;
  e.rate_scale = 0.1;
  e.seed = seed;
  return e;
}

Status side_by_side(int parts, int threads, const std::function<Status(int)>& job) {
  std::vector<Status> status(static_cast<std::size_t>(parts));
  const int at_once = std::max(1, std::min(threads, parts));
  for (int k0 = 0; k0 < parts; k0 += at_once) {
    std::vector<std::thread> pool;
    for (int k = k0; k < std::min(parts, k0 + at_once); ++k)
      pool.emplace_back([&, k] { status[static_cast<std::size_t>(k)] = job(k); });
    for (auto& th : pool) th.join();
  }
  for (const Status& s : status)
    if (!s) return s;
  return {};
}

Status Context::save() {
  state.elapsed_s = elapsed();
  if (static_cast<int>(stage) < kStages)
    state.stage_s[static_cast<std::size_t>(stage)] = stage_spent_before + (state.elapsed_s - stage_began);
  if (auto s = write_text_atomically(path(kCandidatesFile), candidates_csv(candidates)); !s) return s;
  return write_text_atomically(path(kStateFile), state.text());
}

Result<Candidate> Context::add_candidate(const std::string& stage, std::int64_t id, const std::string& file,
                                         policy::Policy& p) {
  if (std::error_code ec; !fs::exists(path(file), ec))
    if (auto s = p.save(path(file)); !s) return Error{s.message()};
  auto sc = score(p, o.params, o.bar);
  if (!sc) return Error{sc.message()};
  std::lock_guard<std::mutex> lock(mutex);
  Candidate k{stage, id, file, elapsed(), *sc};
  bool replaced = false;
  for (Candidate& old : candidates)
    if (old.stage == stage && old.id == id) old = k, replaced = true;
  if (!replaced) candidates.push_back(k);
  // One order whatever the order they were made in (learners side by side): by stage, then
  // transitions or round, then learner; the best of equals is then the same in every run.
  auto rank = [](const Candidate& x) { return from_tqc(x) ? 0 : x.stage == "dagger" ? 1 : 2; };
  std::stable_sort(candidates.begin(), candidates.end(), [&](const Candidate& a, const Candidate& b) {
    return std::make_tuple(rank(a), a.id, a.stage) < std::make_tuple(rank(b), b.id, b.stage);
  });
  log(std::string(stage) + " candidate " + std::to_string(id) + ": " + sc->line() + " (" + file + ")");
  Progress pr;
  pr.stage = state.stage;
  pr.latest = k;
  progress(pr);
  if (auto s = save(); !s) return Error{s.message()};
  return k;
}

void Context::progress(Progress p) {
  if (!on_progress) return;
  if (p.units.empty() && p.stage == last.stage) {
    p.fraction = last.fraction, p.units = last.units, p.eta_s = last.eta_s;
    if (p.detail.empty()) p.detail = last.detail;
  }
  if (!p.latest && last.latest && p.stage == last.stage) p.latest = last.latest;
  last = p;
  p.elapsed_s = elapsed();
  p.budget_s = o.budget_s;
  if (const Candidate* b = best()) p.best = *b;
  on_progress(p);
}

Result<RunSummary> run(const RecipeOptions& options, bool resume, const std::atomic<bool>& stop,
                       const std::function<void(const Progress&)>& on_progress,
                       const std::function<void(const std::string&)>& log, const TqcRunner& tqc_runner) {
  if (auto p = options.validate(); !p.empty()) return Error{join_problems(p)};
  std::optional<policy::Policy> init;
  if (!options.init_from.empty() && !resume) {
    auto p = load_start_policy(options.init_from);
    if (!p) return Error{p.message()};
    init = std::move(*p);
  }
  const std::string state_path = options.out_dir + "/" + kStateFile;
  RecipeState state;
  std::vector<Candidate> candidates;
  if (resume) {
    auto text = read_text(state_path);
    if (!text) return Error{options.out_dir + " holds no make-policy run to resume (no " + kStateFile + ")"};
    auto parsed = RecipeState::parse(*text, state_path);
    if (!parsed) return Error{parsed.message()};
    state = *parsed;
    // The plant the run was made for: a parameter file edited since would change it silently.
    const std::string plant = options.out_dir + "/" + kPlantFile;
    if (auto saved = read_text(plant); saved && *saved != plant_text(options))
      return Error{"the parameters (or their spread) differ from the run's (" + plant +
                   "): give the run's --params, --set and --identify-report as they were"};
    const std::string table = options.out_dir + "/" + kCandidatesFile;
    if (std::error_code ec; fs::exists(table, ec)) {
      auto t = read_text(table);
      if (!t) return Error{t.message()};
      auto c = parse_candidates(*t, table);
      if (!c) return Error{c.message()};
      candidates = *c;
    }
  } else {
    std::error_code ec;
    if (fs::exists(options.out_dir, ec) && !fs::is_empty(options.out_dir, ec))
      return Error{options.out_dir + " is not empty: give a new directory, or --resume the run in it"};
    fs::create_directories(options.out_dir, ec);
    if (ec) return Error{"cannot create " + options.out_dir + ": " + ec.message()};
    if (!options.saved_options.empty())
      if (auto s = write_text_atomically(options.out_dir + "/" + kArgsFile, options.saved_options); !s) return Error{s.message()};
    if (auto s = write_text_atomically(options.out_dir + "/" + kPlantFile, plant_text(options)); !s) return Error{s.message()};
    if (init) {
      if (auto s = init->save(options.out_dir + "/init.rdpol"); !s) return Error{s.message()};
      state.teacher = "init.rdpol";
      state.stage = Stage::kDagger;
    }
  }
  auto say = [&](const std::string& line) {
    if (log) log(line);
  };
  Context c{options, state, candidates, stop, on_progress, say, state.elapsed_s, std::chrono::steady_clock::now(), 0, {}, {}, state.stage, 0, 0, tqc_runner};
  c.stage_began = state.elapsed_s, c.stage_spent_before = state.stage_s[std::min<std::size_t>(static_cast<std::size_t>(state.stage), kStages - 1)];
  if (auto s = c.save(); !s) return Error{s.message()};
  say(std::string(resume ? "resumed" : "started") + ": " + options.params_source + ", seed " + std::to_string(options.seed) +
      ", budget " + format_number(options.budget_s / 60, 4) + " min, at stage " + stage_name(state.stage));
  while (state.stage != Stage::kReport && state.stage != Stage::kDone && !stop.load()) {
    const Stage at = state.stage;
    c.deadline_s = stage_deadline(at, options);
    say(std::string("stage ") + stage_name(at) + ": to end by " + format_number(c.deadline_s / 60, 4) + " min into the run (budget " +
        format_number(options.budget_s / 60, 4) + " min)");
    const double began = c.elapsed(), spent_before = state.stage_s[static_cast<std::size_t>(at)];
    // The stage's own save()s carry its time so far (Context::save adds the current stage's).
    c.stage_began = began, c.stage_spent_before = spent_before, c.stage = at;
    Status s = at == Stage::kTqc      ? run_tqc(c)
               : at == Stage::kDagger  ? run_dagger(c)
               : at == Stage::kPlanner ? run_planner(c)
                                       : run_es(c);
    state.stage_s[static_cast<std::size_t>(at)] = spent_before + (c.elapsed() - began);
    if (!s) return Error{s.message()};
    if (state.stage != at)
      say(std::string(stage_name(at)) + ": " + format_number(state.stage_s[static_cast<std::size_t>(at)] / 60, 4) +
          " min in all");
    if (state.stage == at && !stop.load()) return Error{std::string(stage_name(at)) + ": ended without finishing"};
    if (c.elapsed() >= options.budget_s) state.budget_spent = true;
  }
  RunSummary sum;
  sum.stopped = stop.load() && state.stage != Stage::kDone;
  if (sum.stopped) {
    if (auto s = c.save(); !s) return Error{s.message()};
    sum.elapsed_s = c.elapsed();
    if (const Candidate* b = c.best()) sum.best = *b;
    return sum;
  }
  const Candidate* best = c.best();
  if (!best) return Error{"no candidate was made"};
  sum.best = *best;
  const double report_began = c.elapsed();
  c.stage_began = report_began, c.stage_spent_before = state.stage_s[static_cast<std::size_t>(Stage::kReport)];
  c.stage = Stage::kReport;
  auto report = write_report(c, *best);
  if (!report) return Error{"report: " + report.message()};
  std::string shares;
  if (auto s = c.save(); !s) return Error{s.message()};  // the report's time into stage_s
  for (int k = 0; k < kStages; ++k)
    shares += std::string(k ? ", " : "") + stage_name(static_cast<Stage>(k)) + " " +
              format_number(state.stage_s[static_cast<std::size_t>(k)] / 60, 3) + " min (" +
              format_number(100 * state.stage_s[static_cast<std::size_t>(k)] / std::max(1e-9, c.elapsed()), 2) + " %)";
  say("time: " + shares + " of " + format_number(c.elapsed() / 60, 4) + " min");
  sum.report = *report;
  sum.meets_bar = report->score.meets(options.bar);
  sum.budget_spent = state.budget_spent;
  state.stage = Stage::kDone;
  if (auto s = c.save(); !s) return Error{s.message()};
  sum.elapsed_s = c.elapsed();
  return sum;
}

}  // namespace rdip::recipe
