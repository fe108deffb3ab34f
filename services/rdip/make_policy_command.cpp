#include "make_policy_command.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "bus/cli.h"
#include "cli/cli.h"
#include "core/binary_io.h"
#include "core/run_options.h"
#include "core/stop_signal.h"
#include "evaluation_files.h"
#include "make_policy_plane.h"
#include "plane_launcher.h"
#include "make_policy_view.h"
#include "recipe/recipe.h"
#include "recipe/spread.h"

namespace rdip::cli {

namespace {

constexpr const char* kWho = "rdip make-policy";
constexpr int kBelowBar = 4;  // as rdip evaluate's gates

struct MakePolicyArgs {
  recipe::RecipeOptions o;
  std::string params_path;
  std::vector<std::string> sets;
  std::string identify_report;
  std::string budget = "4h";
  std::string es_spread_objective = "alone";
  std::string es_spread_keep = "last";
  bool resume = false;
  PlaneTqcOptions plane;  // --workers: the TQC stage on the training plane
  std::vector<RunOption> run_options;  // what shapes the run (saved in OUT/make_policy.args)
};

std::string args_path(const std::string& out) { return out + "/make_policy.args"; }

// "90", "90s", "45m", "2h", "1h30m": seconds. Errors name the value.
Result<double> parse_duration(const std::string& text) {
  double total = 0;
  std::size_t i = 0;
  bool any = false;
  while (i < text.size()) {
    std::size_t j = i;
    while (j < text.size() && (std::isdigit(static_cast<unsigned char>(text[j])) || text[j] == '.')) ++j;
    const auto v = number_in(text.substr(i, j - i));
    if (!v) break;
    double unit = 1;
    if (j < text.size()) {
      const char u = text[j++];
      unit = u == 'h' ? 3600 : u == 'm' ? 60 : u == 's' ? 1 : -1;
      if (unit < 0) break;
    } else if (any) {
      break;  // "1h30": a unit is needed after the first part
    }
    total += *v * unit;
    any = true;
    i = j;
    if (i == text.size()) return total;
  }
  return Error{"must be a duration such as 7200, 90m, 2h or 1h30m, got '" + text + "'"};
}

// Makes the saved options and, on --resume, compares them: only the budget and the threads
// may change (the threads do not change the result).
int check_run_options(const MakePolicyArgs& a) {
  if (!a.resume) return kOk;
  const auto saved = load_run_options(args_path(a.o.out_dir));
  if (!saved) return report_error(kWho, "--resume: " + a.o.out_dir + " holds no make-policy run (no make_policy.args)"), kBadInput;
  if (const std::string d = run_options_difference(*saved, a.run_options, args_path(a.o.out_dir),
                                                   "only --budget, --threads and the plane's bus options (--domain, --qos-file, "
                                                   "--participant-profile, --discovery-server, --security) may change");
      !d.empty())
    return report_error(kWho, d), kBadInput;
  return kOk;
}

int run_make_policy(MakePolicyArgs a) {
  auto params = model::params_from_options(a.params_path, a.sets);
  if (!params) return report_error(kWho, params.message()), kBadInput;
  a.o.params = *params;
  a.o.params_source = a.params_path.empty() ? "Table 2" : a.params_path;
  if (!a.identify_report.empty()) {
    auto spread = recipe::spread_from_identify_report(a.identify_report, {.base = a.o.dagger.spread});
    if (!spread) return report_error(kWho, "--identify-report: " + spread.message()), kBadInput;
    a.o.field_spread = *spread;
  }
  auto budget = parse_duration(a.budget);
  if (!budget) return report_error(kWho, "--budget: " + budget.message()), kBadInput;
  if (*budget < 1) return report_error(kWho, "--budget: must be at least 1 s, got '" + a.budget + "'"), kBadInput;
  a.o.budget_s = *budget;
  if (a.o.tqc.steps % a.o.tqc.candidate_every != 0)
    return report_error(kWho, "--tqc-steps (" + std::to_string(a.o.tqc.steps) + ") must be a multiple of --candidate-every (" +
                                  std::to_string(a.o.tqc.candidate_every) + ")"),
           kBadInput;
  if (auto p = a.o.validate(); !p.empty()) return report_error(kWho, join_problems(p)), kBadInput;
  if (!a.o.init_from.empty())
    if (auto p = recipe::load_start_policy(a.o.init_from); !p) return report_error(kWho, "--init-from: " + p.message()), kBadInput;
  if (a.plane.workers > 0) {
    if (a.o.tqc.learners > 1)
      return report_error(kWho, "--tqc-learners " + std::to_string(a.o.tqc.learners) +
                                    " takes effect only without --workers (the plane's pool is one learner)"),
             kBadInput;
    if (!a.o.init_from.empty())
      return report_error(kWho, "--workers takes effect only without --init-from (it skips the TQC stage)"), kBadInput;
    if (auto p = plane_problems(recipe::tqc_stage_config(a.o, 0, a.o.out_dir + "/tqc"), a.plane.workers); !p.empty())
      return report_error(kWho, join_problems(p)), kBadInput;
    if (!a.plane.bus.security_dir.empty())
      if (auto p = plane_security_problems(a.plane.bus.security_dir, a.plane.bus.discovery_server); !p.empty())
        return report_error(kWho, "--security: " + join_problems(p)), kBadInput;
  }
  using Objective = recipe::EsStage::SpreadObjective;
  a.o.es.spread_objective = a.es_spread_objective == "alone"      ? Objective::kAlone
                            : a.es_spread_objective == "deployed" ? Objective::kDeployed
                                                                  : Objective::kMixed;
  a.o.es.spread_keep_by_bar = a.es_spread_keep == "bar";
  if (int s = check_run_options(a); s != kOk) return s;
  if (!a.resume && std::filesystem::exists(a.o.out_dir) && !std::filesystem::is_empty(a.o.out_dir))
    return report_error(kWho, "--out " + a.o.out_dir + " is not empty: give a new directory, or --resume the run in it"),
           kBadInput;
  View view(a.o, kWho);
  StopFlag stop;
  StopOnSignal<StopFlag>::install();
  StopOnSignal<StopFlag>::attach(&stop);
  a.o.saved_options = run_options_text(a.run_options);  // written by the run as it claims --out
  auto log = [&](const std::string& line) { view.log(line); };
  if (const std::string wide = recipe::wider_than(a.o.field_spread, a.o.dagger.spread); !wide.empty())
    log("parameter spread wider where " + a.identify_report + " says the fit was unsure: " + wide);
  recipe::TqcRunner runner;
  if (a.plane.workers > 0) runner = plane_tqc_runner(a.plane, log);
  auto r = recipe::run(a.o, a.resume, stop.flag, [&](const recipe::Progress& p) { view.progress(p); }, log, runner);
  StopOnSignal<StopFlag>::detach();
  view.finish();
  if (!r) return report_error(kWho, r.message()), kRunFailed;
  if (r->stopped) {
    std::printf("stopped; continue with: rdip make-policy --resume --out %s (and the same options)\n", a.o.out_dir.c_str());
    return kOk;
  }
  const std::string report_dir = a.o.out_dir + "/report";
  const recipe::FinalReport& f = r->report;
  const std::string policy_path = a.o.out_dir + "/policy.rdpol";
  for (const auto& [name, e] : {std::pair{"alone", &f.alone}, std::pair{"deployed", &f.deployed}})
    if (Status s = write_evaluation_files(report_dir + "/" + name, e->report, e->options, policy_path, e->robustness, kWho); !s)
      return report_error(kWho, s.message()), kOutputFailed;
  view.plot_curve();
  view.done(r->meets_bar ? "done: meets the bar" : "done: below the bar", r->best, f.score);
  std::printf("%s: %s (%s)\nreport: %s/{alone,deployed}/report.json\n", r->meets_bar ? "meets the bar" : "below the bar",
              policy_path.c_str(), f.score.line().c_str(), report_dir.c_str());
  return r->meets_bar ? kOk : kBelowBar;
}

}  // namespace

void add_make_policy_command(CLI::App& app, int& exit_code) {
  auto a = std::make_shared<MakePolicyArgs>();
  CLI::App* c = app.add_subcommand("make-policy", "Make a deployable policy for a rig's parameters, from scratch");
  c->footer(
      "Stages: tqc (TQC with the LQR catch in the loop), dagger (the catch distilled into the policy), planner (the MPPI "
      "planner's labels on the deployed student's states), es (evolution strategies on its return), report. Every candidate is scored on the parameters given; the best is OUT/policy.rdpol "
      "(and policy.onnx), evaluated as rdip evaluate does in OUT/report/alone and OUT/report/deployed. Exit 0 when it meets "
      "the bar, 4 when not, 2 for bad input, 3 when a stage failed; Ctrl-C stops at a safe point (--resume continues "
      "exactly). docs/training.md, 'make-policy'.");
  auto& o = a->o;
  c->add_option("--out", o.out_dir, "Run directory (new, or with --resume the run's)")->required();
  c->add_flag("--resume", a->resume, "Continue the run in --out where it stopped");
  c->add_option("--params", a->params_path, "The rig's parameter YAML (rdip identify's --out; default Table 2)");
  c->add_option("--set", a->sets, "NAME=VALUE model parameter override; repeatable");
  c->add_option("--identify-report", a->identify_report,
                "rdip identify's --report JSON: train under a wider parameter spread where it says a parameter is not "
                "determined (3 standard errors where it is, at least +-10 %; +-20 % where not)");
  c->add_option("--budget", a->budget, "Wall time for the whole run: seconds, or 90m, 2h, 1h30m")->capture_default_str();
  c->add_option("--seed", o.seed, "Seed of every stage")->capture_default_str();
  c->add_option("--threads", o.threads, "Threads of the TQC updates (the critics side by side; one per learner with --tqc-learners), the labelling and ES (the result does not depend on it)")
      ->check(in_range(1, 256))->capture_default_str();
  c->add_option("--init-from", o.init_from, "Start from this policy (.rdpol) instead of training one: a rig near Table 2");
  c->add_option("--tqc-steps", o.tqc.steps, "TQC stage: transitions at most")->check(finite_at_least(1))->capture_default_str();
  c->add_option("--candidate-every", o.tqc.candidate_every, "TQC stage: transitions between candidates")
      ->check(finite_at_least(1))->capture_default_str();
  c->add_option("--tqc-learners", o.tqc.learners, "TQC stage: learners side by side, each on its own seed and core")
      ->check(in_range(1, 16))->capture_default_str();
  c->add_option("--workers", a->plane.workers,
                "TQC stage on the training plane: this many simulation workers, with the replay buffer and the learner, "
                "as processes over DDS (0: in this process, bit-exact on --resume; the plane's resume is not)")
      ->check(in_range(0, 256))->capture_default_str();
  const std::vector<CLI::Option*> bus = bus::add_launch_bus_options(*c, a->plane.bus, "With --workers: ");
  c->add_option("--envs", o.tqc.envs, "TQC stage: environments stepped together (with --workers, shared among the workers)")->check(in_range(1, 4096))->capture_default_str();
  c->add_option("--dagger-rounds", o.dagger.rounds, "DAgger stage: rounds")->check(in_range(0, 1000))->capture_default_str();
  c->add_option("--dagger-labels", o.dagger.labels, "DAgger stage: labels per round")->check(in_range(2, 1e8))->capture_default_str();
  c->add_option("--planner-rounds", o.planner.rounds, "Planner stage: rounds of MPPI labels (0: none)")
      ->check(in_range(0, 1000))->capture_default_str();
  c->add_option("--planner-labels", o.planner.labels, "Planner stage: labels per round")->check(in_range(2, 1e8))->capture_default_str();
  c->add_option("--es-iterations", o.es.iterations, "ES stage: iterations on the parameters given")
      ->check(in_range(0, 1e6))->capture_default_str();
  c->add_option("--es-spread-iterations", o.es.spread_iterations, "ES stage: iterations with parameter spread after them")
      ->check(in_range(0, 1e6))->capture_default_str();
  c->add_option("--es-extra-rounds", o.es.extra_rounds,
                "ES stage: pairs of parts more while the best candidate is short of the bar (with --es-reward-margin)")
      ->check(in_range(0, 1000))->capture_default_str();
  c->add_option("--es-reward-margin", o.es.reward_margin,
                "ES stage: the reward above the bar's that ends the extra rounds (the report's held-out figure may fall short)")
      ->check(in_range(0, 1000))->capture_default_str();
  c->add_option("--es-spread-objective", a->es_spread_objective,
                "ES stage: the spread parts' return: alone (the policy alone under the spread), deployed (the policy with "
                "the LQR catch, as the bar's spread cell) or mixed (half the episodes alone on the parameters given, half "
                "deployed under the spread); docs/training.md, session 22")
      ->check(CLI::IsMember({"alone", "deployed", "mixed"}))
      ->capture_default_str();
  c->add_option("--es-spread-keep", a->es_spread_keep,
                "ES stage: the spread parts keep the last iterate, or the best by the bar (scored at each validation on "
                "a seed of its own)")
      ->check(CLI::IsMember({"last", "bar"}))
      ->capture_default_str();
  c->add_option("--trials", o.bar.trials, "Trials per cell of every evaluation")->check(in_range(1, 1000))->capture_default_str();
  c->add_option("--reward-episodes", o.bar.reward_episodes, "Eq. (15) episodes of every mean reward")
      ->check(in_range(1, 100000))->capture_default_str();
  c->add_option("--min-deployed", o.bar.deployed_cell, "Bar: the deployed controller's worst cell")->check(in_range(0, 1))->capture_default_str();
  c->add_option("--min-alone", o.bar.alone_cell, "Bar: the policy alone's worst cell")->check(in_range(0, 1))->capture_default_str();
  c->add_option("--min-reward", o.bar.alone_reward, "Bar: the policy alone's mean reward")->check(in_range(0, 1000))->capture_default_str();
  c->add_option("--min-spread", o.bar.spread_cell, "Bar: the deployed controller's worst cell with parameters +-10 %")
      ->check(in_range(0, 1))->capture_default_str();
  c->callback([a, c, bus, &exit_code] {
    std::set<std::string> may_change = {"--resume", "--out", "--budget", "--threads"};
    for (const CLI::Option* o : bus) {
      if (a->plane.workers == 0 && o->count() > 0) {
        report_error(kWho, o->get_name() + " takes effect only with --workers");
        exit_code = kBadInput;
        return;
      }
      may_change.insert(o->get_name());
    }
    a->run_options = run_options_of(*c, may_change);
    exit_code = run_make_policy(*a);
  });
}

}  // namespace rdip::cli
