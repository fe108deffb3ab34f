// Stage 4: evolution strategies on the closed-loop return (recipe/options.h, EsStage;
// scripts/finetune_es.sh's two stages as its two parts), from the best student of the planner and
// DAgger stages (or the teacher when there is none). Part 0 runs the policy alone on the plant's
// parameters and keeps the iterate of the best validation; part 1 runs with every episode's
// parameters off by up to +-spread and keeps the last, on the policy alone's return (or, by
// EsStage::spread_objective, the deployed controller's or half each); while the best candidate is
// short of the bar (with EsStage::reward_margin on the reward), pairs of such parts follow (2
// and 3, ...). Each part's files: es/part-P.rdpol (the kept iterate), es/part-P.kept (its
// validation), es/part-P.es (the optimiser's state, at every validation and at a stop),
// es/part-P.csv (the curve). The validation is the policy alone's mean reward of
// validate_episodes Eq. (15) episodes of 10 s on seeds of its own (rdip-lab finetune's). The
// result does not depend on the thread count (es/es.h), and a resume continues exactly: a stop
// saves the state where it is without validating there (an uninterrupted run would not have).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/binary_io.h"
#include "core/format.h"
#include "es/es.h"
#include "eval/evaluator.h"
#include "recipe/candidate.h"
#include "recipe/stages.h"

namespace rdip::recipe {

namespace {

namespace fs = std::filesystem;

constexpr std::uint64_t kValidateSeed = 777'000'001;  // rdip-lab finetune's validation episodes
constexpr std::uint64_t kKeepSeed = kSelectionSeed + 1;  // EsStage::spread_keep_by_bar's scores (not the selection's)

std::string score_text(const Score& s) {
  std::string t = "score";
  for (double v : {s.alone_cell, s.deployed_cell, s.spread_cell, s.alone_reward, s.deployed_reward}) {
    t += ' ';
    t += format_number(v, 17);
  }
  return t;
}

std::string part_file(int part, const char* ext) { return "es/part-" + std::to_string(part) + ext; }

eval::EvalOptions objective_options(const Context& c, int episodes, int steps, double at_equilibrium, double spread,
                                    bool deployed) {
  eval::EvalOptions o;
  o.env = training_env(c.o, 0);
  o.reward_episodes = episodes;
  o.env.episode_steps = steps;
  o.env.start.at_equilibrium = at_equilibrium;
  o.env.param_spread = spread;
  if (spread > 0) o.env.field_spread = c.o.field_spread;  // wider where identification was unsure
  if (deployed) {  // as the bar's deployed evaluation (recipe/candidate.cpp): the catch on the plant's model
    o.lqr_catch = true;
    o.catch_options.lqr_model = c.o.params;
  }
  return o;
}

// Even parts run on the plant's parameters and keep the best validation; odd ones with
// parameter spread, and keep the last (parts 2 and up: EsStage::extra_rounds).
bool spread_part(int part) { return part % 2 == 1; }

// The parts the stage runs while it goes on: the first two, and pairs after them.
int planned_parts(const Context& c) { return std::max(2, c.state.es_part + (spread_part(c.state.es_part) ? 1 : 2)); }

// One part, from `start`; returns the kept policy.
Result<policy::Policy> run_part(Context& c, int part, const policy::Policy& start, bool& cut) {
  const EsStage& e = c.o.es;
  const bool keep_last = spread_part(part);
  const int iterations = keep_last ? e.spread_iterations : e.iterations;
  es::EsOptions eo;
  eo.pairs = e.pairs, eo.sigma = e.sigma, eo.lr = e.lr, eo.threads = c.o.threads;
  eo.seed = c.o.seed * 1000 + 21 * static_cast<std::uint64_t>(part);
  auto created = es::Es::create(policy::get_params(start), eo);
  if (!created) return Error{created.message()};
  es::Es& opt = *created;
  using Objective = EsStage::SpreadObjective;
  const Objective how = keep_last ? e.spread_objective : Objective::kAlone;
  // kMixed: the first half of the episodes alone on the plant, the rest deployed under the spread.
  const int alone_episodes = how == Objective::kMixed ? e.episodes / 2 : e.episodes;
  const double spread = keep_last ? e.spread : 0.0;
  const eval::EvalOptions train = objective_options(c, alone_episodes, e.episode_steps, 0.25,
                                                    how == Objective::kMixed ? 0.0 : spread, how == Objective::kDeployed);
  const eval::EvalOptions train_deployed =
      objective_options(c, e.episodes - alone_episodes, e.episode_steps, 0.25, spread, true);
  const eval::EvalOptions check = objective_options(c, e.validate_episodes, 1000, 0.0, 0.0, false);
  std::vector<policy::Policy> workers(static_cast<std::size_t>(c.o.threads), start);
  auto validate = [&](const std::vector<float>& theta) {
    policy::set_params(workers[0], theta);
    return eval::mean_return(workers[0], check, kValidateSeed);
  };
  const std::string state_path = c.path(part_file(part, ".es")), kept_path = c.path(part_file(part, ".rdpol")),
                    best_path = c.path(part_file(part, ".kept")), curve_path = c.path(part_file(part, ".csv"));
  double best = -1e300;
  // keep_by_bar: the kept iterate's score by the bar (part-P.kept's second line).
  const bool keep_by_bar = keep_last && e.spread_keep_by_bar;
  Score best_score;
  auto bar_score = [&](const std::vector<float>& theta) {
    policy::set_params(workers[0], theta);
    return score(workers[0], c.o.params, c.o.bar, kKeepSeed);
  };
  auto kept_text = [&](double v) {
    std::string t = "validation " + format_number(v, 17) + "\n";
    if (keep_by_bar) t += score_text(best_score) + "\n";
    return t;
  };
  if (std::error_code ec; fs::exists(state_path, ec)) {
    std::ifstream in(state_path, std::ios::binary);
    if (auto s = opt.load(in); !s) return Error{state_path + ": " + s.message()};
    std::ifstream b(best_path);
    std::string word;
    if (!(b >> word >> best) || word != "validation") return Error{best_path + ": no 'validation VALUE'"};
    if (keep_by_bar && !(b >> word >> best_score.alone_cell >> best_score.deployed_cell >> best_score.spread_cell >>
                         best_score.alone_reward >> best_score.deployed_reward && word == "score"))
      return Error{best_path + ": no 'score A D S RA RD'"};
    if (auto s = cut_curve(curve_path, opt.iteration()); !s) return Error{s.message()};
  } else {
    auto v = validate(opt.params());
    if (!v) return Error{v.message()};
    best = *v;
    if (keep_by_bar) {
      auto sc = bar_score(opt.params());
      if (!sc) return Error{sc.message()};
      best_score = *sc;
    }
    if (auto s = start.save(kept_path); !s) return Error{s.message()};
    if (auto s = write_text_atomically(best_path, kept_text(best)); !s) return Error{s.message()};
    if (auto s = write_text_atomically(curve_path, "iteration,mean_score,validation\n0,," + format_number(best, 17) + "\n"); !s)
      return Error{s.message()};
    if (auto s = save_state_atomically(opt, state_path); !s) return Error{s.message()};
  }
  const es::Objective objective = [&](int w, const std::vector<float>& theta, std::uint64_t seed) -> Result<double> {
    policy::Policy& p = workers[static_cast<std::size_t>(w)];
    policy::set_params(p, theta);
    auto r = eval::mean_return(p, train, seed);
    if (!r || how != Objective::kMixed) return r;
    // The deployed episodes on seeds of their own (BatchEnv seeds episode k from seed + k).
    auto d = eval::mean_return(p, train_deployed, seed + 1'000'003);
    if (!d) return d;
    return (alone_episodes * *r + (e.episodes - alone_episodes) * *d) / e.episodes;
  };
  const auto session_start = std::chrono::steady_clock::now();
  const int first = opt.iteration();
  while (opt.iteration() < iterations) {
    if (c.stop.load()) break;
    if (c.past_deadline()) {
      cut = true;
      break;
    }
    auto it = opt.step(objective);
    if (!it) return Error{it.message()};
    std::string validation;
    const bool at_check = opt.iteration() % e.validate_every == 0 || opt.iteration() == iterations;
    if (at_check) {
      auto v = validate(opt.params());
      if (!v) return Error{v.message()};
      validation = format_number(*v, 17);
      bool keep = *v >= best || keep_last;
      if (keep_by_bar) {
        auto sc = bar_score(opt.params());
        if (!sc) return Error{sc.message()};
        keep = better(*sc, best_score, c.o.bar);
        if (keep) best_score = *sc;
      }
      if (keep) {
        best = keep_by_bar ? *v : std::max(best, *v);
        policy::Policy kept = start;
        policy::set_params(kept, opt.params());
        char note[200];
        std::snprintf(note, sizeof note, "rdip make-policy: evolution strategies part %d, %d iterations of %d pairs%s; validation %.1f",
                      part, opt.iteration(), e.pairs, keep_last ? " with parameter spread" : "", *v);
        kept.set_notes(note);
        if (auto s = kept.save(kept_path); !s) return Error{s.message()};
        if (auto s = write_text_atomically(best_path, kept_text(*v)); !s) return Error{s.message()};
      }
    }
    std::ofstream(curve_path, std::ios::app) << it->iteration << ',' << format_number(it->mean_score, 17) << ',' << validation << "\n";
    if (at_check)
      if (auto s = save_state_atomically(opt, state_path); !s) return Error{s.message()};
    Progress p;
    p.stage = Stage::kEs;
    const int parts = planned_parts(c), pairs_before = part / 2;
    const int total = (parts / 2) * (e.iterations + e.spread_iterations);
    const int done = pairs_before * (e.iterations + e.spread_iterations) + (keep_last ? e.iterations : 0) + opt.iteration();
    p.fraction = static_cast<double>(done) / total;
    p.units = "iteration " + std::to_string(done) + " of " + std::to_string(total);
    const double per_it = std::chrono::duration<double>(std::chrono::steady_clock::now() - session_start).count() /
                          (opt.iteration() - first);
    p.eta_s = per_it * (total - done);
    char detail[128];
    std::snprintf(detail, sizeof detail, "part %d%s, score %.1f, best validation %.1f", part,
                  keep_last ? " (parameter spread)" : "", it->mean_score, best);
    p.detail = detail;
    c.progress(p);
  }
  if (c.stop.load() && opt.iteration() < iterations) {
    // Where it is, without validating there (an uninterrupted run would not have).
    if (auto s = save_state_atomically(opt, state_path); !s) return Error{s.message()};
  }
  auto kept = policy::Policy::load(kept_path);
  if (!kept) return Error{kept.message()};
  return *kept;
}

}  // namespace

Status run_es(Context& c) {
  std::error_code ec;
  fs::create_directories(c.path("es"), ec);
  if (ec) return Error{"es: cannot create " + c.path("es") + ": " + ec.message()};
  // The best student of the planner and DAgger stages (the teacher when there is none).
  const Candidate* from = c.best("planner");
  if (const Candidate* d = c.best("dagger"); d && (!from || better(d->score, from->score, c.o.bar))) from = d;
  const std::string start_file =
      c.state.es_part == 0 ? (from ? from->file : c.state.teacher) : part_file(c.state.es_part - 1, ".rdpol");
  auto start = policy::Policy::load(c.path(start_file));
  if (!start) return Error{"es: " + start.message()};
  policy::Policy current = *start;
  std::string why = "both parts done";
  for (int part = c.state.es_part;; ++part) {
    if (part >= 2 && !spread_part(part)) {  // another pair only while short of the bar with its margin
      const Candidate* b = c.best();
      Bar aim = c.o.bar;
      aim.alone_reward += c.o.es.reward_margin;
      if (b && b->score.meets(aim)) {
        why = part == 2 ? "both parts done" : "the bar met with its margin after part " + std::to_string(part - 1);
        break;
      }
      if (part >= 2 + 2 * c.o.es.extra_rounds) {
        why = "both parts and " + std::to_string(c.o.es.extra_rounds) + " more pairs done";
        break;
      }
      c.log("es: the best candidate (" + (b ? b->score.line() : std::string("none")) + ") is short of the bar with a reward " +
            "margin of " + format_number(c.o.es.reward_margin) + ": parts " + std::to_string(part) + " and " +
            std::to_string(part + 1));
    }
    if (spread_part(part)) {
      using Objective = EsStage::SpreadObjective;
      const Objective how = c.o.es.spread_objective;
      c.log("es: part " + std::to_string(part) + " with parameter spread, on " +
            (how == Objective::kMixed      ? "the mixed return (half alone on the plant, half deployed under the spread)"
             : how == Objective::kDeployed ? "the deployed controller's return"
                                           : "the policy alone's return"));
    }
    bool cut = false;
    auto kept = run_part(c, part, current, cut);
    if (!kept) return Error{"es: part " + std::to_string(part) + ": " + kept.message()};
    if (c.stop.load()) return c.save();
    auto added = c.add_candidate("es", part, part_file(part, ".rdpol"), *kept);
    if (!added) return Error{"es: part " + std::to_string(part) + ": " + added.message()};
    current = *kept;
    c.state.es_part = part + 1;
    if (auto s = c.save(); !s) return s;
    if (cut) {
      why = "the budget's share for it was spent";
      break;
    }
  }
  c.log("es: done (" + why + ")");
  c.state.stage = Stage::kReport;
  return c.save();
}

}  // namespace rdip::recipe
