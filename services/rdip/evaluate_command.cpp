#include "evaluate_command.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "cli/cli.h"
#include "cli/deployed_path.h"
#include "evaluation_files.h"
#include "gnuplot.h"
#include "core/binary_io.h"
#include "core/format.h"
#include "eval/evaluator.h"
#include "mpc/planned_controller.h"
#include "model/params.h"
#include "cli/catch_options.h"

namespace rdip::cli {

namespace {

constexpr const char* kWho = "rdip evaluate";
constexpr int kBelowBar = 4;

struct EvaluateArgs {
  std::string policy;
  std::string out_dir;
  eval::EvalOptions eval;
  std::string params_path;
  std::vector<std::string> sets;
  std::string controller_params;  // --controller-params: the controller's model (its --params)
  double min_success = -1;  // fail (exit 4) below this success rate in any of the 16 cells
  double min_reward = -1;   // fail (exit 4) below this mean reward
  std::vector<double> lqr_q;  // --lqr-q: the catch's LQR state weights (empty: its defaults)
  // The deployed path for the main evaluation (EnvOptions::encoders, latency_steps, param_spread).
  DeployedPathArgs path;
  double param_spread = 0;
  bool plan = false;               // --plan: eval.plan = planning
  mpc::MppiOptions planning = mpc::default_planning();  // the --plan-* options
  bool robustness = false;         // also the matrix and recovery under eval::robustness_conditions
  double min_robust_success = -1;  // fail (exit 4) below this rate in any cell of any condition
};

const char* kNames[4] = {"EP0 down-down", "EP1 down-up", "EP2 up-down", "EP3 up-up"};

void print_report(const eval::EvalReport& r, const env::EnvOptions& e, bool lqr_catch,
                  const std::optional<mpc::MppiOptions>& plan) {
  if (lqr_catch) std::printf("controller: the policy with the LQR catching near the target (--lqr-catch)\n");
  if (plan)
    std::printf("planning at run time (--plan): a fresh MPPI plan at every step from the measured state, %d samples "
                "over %d steps, sigma %g, temperature %g, %d iteration(s)\n",
                plan->samples, plan->horizon, plan->sigma, plan->temperature, plan->iterations);
  if (e.encoders.on() || e.latency_steps > 0 || e.param_spread > 0)
    std::printf("deployed path: encoders %d/%d/%d counts%s, latency %g ms, parameter spread +-%g %%\n",
                e.encoders.counts_theta, e.encoders.counts_alpha, e.encoders.counts_beta,
                !e.encoders.on()                                     ? ""
                : e.encoders.rates == env::RateEstimate::kDifference  ? " (rates by the backward difference)"
                : e.encoders.rates == env::RateEstimate::kCompensated ? " (rates by the compensated difference)"
                    : (" (rates by the observer, " + format_number(e.encoders.observer.bandwidth) + " rad/s)").c_str(),
                e.latency_steps * e.dt * 1e3, 100 * e.param_spread);
  std::printf("success rate, from (rows) to (columns):\n%16s", "");
  for (int j = 0; j < 4; ++j) std::printf("%15s", kNames[j]);
  std::printf("\n");
  for (int i = 0; i < 4; ++i) {
    std::printf("%16s", kNames[i]);
    for (int j = 0; j < 4; ++j) std::printf("%15.2f", r.matrix[i][j].rate());
    std::printf("\n");
  }
  std::printf("worst transition %.2f, worst hold %.2f\n", r.worst_transition_rate(), r.worst_hold_rate());
  std::printf("settled for good after [s], median (slowest) of the successful trials:\n");
  for (int i = 0; i < 4; ++i) {
    std::printf("%16s", kNames[i]);
    for (int j = 0; j < 4; ++j) {
      const eval::Cell& c = r.matrix[i][j];
      if (c.settle_s.empty())
        std::printf("%15s", "-");
      else
        std::printf("    %4.1f (%4.1f)", c.settle_median_s(), c.settle_max_s());
    }
    std::printf("\n");
  }
  std::printf("mean episode reward over %d Eq. (15) episodes: %.1f (paper: 897)%s\n", r.reward_episodes, r.mean_reward,
              e.reward == env::RewardForm::kPrinted ? ", Eq. (16) as printed" : "");
  const eval::RewardBreakdown& b = r.reward_breakdown;
  std::printf("  per-step reward by second:");
  for (double v : b.per_second) std::printf(" %.2f", v);
  std::printf("\n  Eq. (16)'s factors by second (episodes still running):\n");
  const char* names[7] = {"u", "theta", "alpha", "beta", "theta'", "alpha'", "beta'"};
  for (int j = 0; j < 7; ++j) {
    std::printf("    %-7s", names[j]);
    for (const auto& f : b.per_second_factors) std::printf(" %.2f", f[j]);
    std::printf("\n");
  }
  std::printf("  return by target: EP0 %.0f, EP1 %.0f, EP2 %.0f, EP3 %.0f; %d episodes ended by a limit\n",
              b.return_by_target[0], b.return_by_target[1], b.return_by_target[2], b.return_by_target[3], b.terminated);
  if (auto m = eval::block_means(b.episode_returns, 10, 897.0))
    std::printf("  episode returns: std %.0f; means of 10 episodes in turn (the paper's statistic, Fig. 6): %.1f %% of %d "
                "blocks >= 897, the largest %.1f\n",
                m->episode_std, 100.0 * m->share_at_least, m->blocks, m->max_mean);
  std::printf("  last 2 s, per step: reward %.3f; factors u %.3f theta %.3f alpha %.3f beta %.3f theta' %.3f alpha' %.3f beta' %.3f\n",
              b.final_reward, b.final_factors[0], b.final_factors[1], b.final_factors[2], b.final_factors[3],
              b.final_factors[4], b.final_factors[5], b.final_factors[6]);
  std::printf("recovery (alpha', beta' impulse):");
  for (int e = 0; e < 4; ++e) std::printf("  EP%d %.2f/%.2f", e, r.recovery[e][0].rate(), r.recovery[e][1].rate());
  std::printf("\n");
}

// Over the 12 off-diagonal cells.
double mean_transition_rate(const eval::EvalReport& r) {
  double sum = 0;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      if (i != j) sum += r.matrix[i][j].rate();
  return sum / 12;
}

void print_robustness(const std::vector<eval::ConditionReport>& conditions, int trials) {
  std::printf("robustness (%d trials per cell and recovery case):\n", trials);
  std::printf("  %-34s  transitions  holds                 recovery\n", "condition");
  std::printf("  %-34s  mean  worst  EP0  EP1  EP2  EP3    mean\n", "");
  for (const auto& [c, r] : conditions) {
    double recovered = 0;
    for (const auto& e : r.recovery) recovered += e[0].rate() + e[1].rate();
    std::printf("  %-34s  %4.2f  %4.2f   %4.2f %4.2f %4.2f %4.2f   %4.2f\n", c.label.c_str(), mean_transition_rate(r),
                r.worst_transition_rate(), r.matrix[0][0].rate(), r.matrix[1][1].rate(), r.matrix[2][2].rate(),
                r.matrix[3][3].rate(), recovered / 8);
  }
}

// The deployed-path options (--param-spread is checked as it is parsed).
Status apply_deployed_path(const EvaluateArgs& a, env::EnvOptions& e) {
  if (auto st = apply_deployed_path(a.path, e); !st) return st;
  e.param_spread = a.param_spread;
  return Status::Ok();
}

int run_evaluate(EvaluateArgs a) {
  auto policy = policy::Policy::load(a.policy);
  if (!policy) {
    report_error(kWho, policy.message());
    return kBadInput;
  }
  if (auto p = model::params_from_options(a.params_path, a.sets, a.eval.env.params); p)
    a.eval.env.params = *p;
  else {
    report_error(kWho, p.message());
    return kBadInput;
  }
  if (!a.controller_params.empty()) {
    if (!a.eval.lqr_catch && !a.plan)
      return report_error(kWho, "--controller-params takes effect only with --lqr-catch or --plan"), kBadInput;
    auto m = model::params_from_options(a.controller_params, {});
    if (!m) return report_error(kWho, "--controller-params: " + m.message()), kBadInput;
    a.eval.catch_options.lqr_model = *m;
  }
  for (std::size_t i = 0; i < a.lqr_q.size() && i < a.eval.lqr.q.size(); ++i) a.eval.lqr.q[i] = a.lqr_q[i];
  if (auto st = apply_deployed_path(a, a.eval.env); !st) {
    report_error(kWho, st.message());
    return kBadInput;
  }
  if (a.plan) a.eval.plan = a.planning;
  auto report = eval::evaluate(*policy, a.eval);
  if (!report) {
    report_error(kWho, report.message());
    return kBadInput;
  }
  print_report(*report, a.eval.env, a.eval.lqr_catch, a.eval.plan);
  std::vector<eval::ConditionReport> robust;
  if (a.robustness) {
    // The main evaluation on the nominal path is the nominal condition already (same seed, same
    // starts; evaluator_test checks it): it is not run twice.
    const env::EnvOptions& e = a.eval.env;
    const bool main_is_nominal = !e.encoders.on() && e.latency_steps == 0 && e.param_spread == 0;
    auto conditions = eval::robustness_conditions(e);
    if (main_is_nominal) {
      robust.push_back({conditions.front(), *report});
      conditions.erase(conditions.begin());
    }
    auto rest = eval::evaluate_robustness(*policy, a.eval, conditions);
    if (!rest) {
      report_error(kWho, rest.message());
      return kBadInput;
    }
    robust.insert(robust.end(), rest->begin(), rest->end());
    print_robustness(robust, a.eval.trials);
  }
  if (!a.out_dir.empty()) {
    if (Status st = write_evaluation_files(a.out_dir, *report, a.eval, a.policy, robust, kWho); !st) {
      report_error(kWho, st.message());
      return kOutputFailed;
    }
    std::printf("wrote %s/report.json, matrix.csv, heatmap.png%s\n", a.out_dir.c_str(),
                robust.empty() ? "" : " and matrix_CONDITION.csv, heatmap_CONDITION.png per condition");
  }
  std::string below;
  if (a.min_success >= 0 && report->worst_cell_rate() < a.min_success) below += " --min-success";
  if (a.min_reward >= 0 && report->mean_reward < a.min_reward) below += " --min-reward";
  for (const auto& c : robust)
    if (a.min_robust_success >= 0 && c.report.worst_cell_rate() < a.min_robust_success)
      below += " --min-robust-success (" + c.condition.name + " " + format_number(c.report.worst_cell_rate(), 2) + ")";
  if (!below.empty()) {
    report_error(kWho, "below the bar:" + below);
    return kBelowBar;
  }
  return kOk;
}

}  // namespace

void add_evaluate_command(CLI::App& app, int& exit_code) {
  auto a = std::make_shared<EvaluateArgs>();
  CLI::App* c = app.add_subcommand("evaluate", "Evaluate an exported policy: transition matrix, mean reward, recovery");
  c->footer("Exit status: 0 done; 2 bad input; 1 the report could not be written; 4 below --min-success, --min-reward or --min-robust-success.");
  c->add_option("policy", a->policy, "Exported policy file (.rdpol)")->required();
  c->add_option("--out-dir", a->out_dir, "Write report.json, matrix.csv and heatmap.png here (and per robustness condition)");
  // The bounds are eval::EvalOptions::validate()'s, checked here so that the message names the flag.
  c->add_option("--trials", a->eval.trials, "Trials per transition, hold and recovery case")
      ->capture_default_str()
      ->check(in_range(1, eval::EvalOptions::kMaxTrials));
  c->add_option("--reward-episodes", a->eval.reward_episodes, "Eq. (15) episodes for the mean reward")
      ->capture_default_str()
      ->check(in_range(1, eval::EvalOptions::kMaxRewardEpisodes));
  c->add_option("--seed", a->eval.seed, "Seed of the start perturbations and episodes")
      ->capture_default_str()
      ->check(whole_number());
  c->add_option("--angle-tol", a->eval.tolerance.angle, "Success: |wrapped angle error| [rad]")
      ->capture_default_str()
      ->check(above(0));
  c->add_option("--rate-tol", a->eval.tolerance.rate, "Success: |alpha'|, |beta'| [rad/s]")
      ->capture_default_str()
      ->check(above(0));
  c->add_option("--max-arm-speed", a->eval.env.limits.max_arm_speed, "Arm speed limit that fails a trial [rad/s]")
      ->capture_default_str()
      ->check(finite_at_least(0));
  c->add_option("--impulse-dalpha", a->eval.impulse_dalpha, "Recovery: the impulse added to alpha' [rad/s]")
      ->capture_default_str()
      ->check(finite_number());
  c->add_option("--impulse-dbeta", a->eval.impulse_dbeta, "Recovery: the impulse added to beta' [rad/s]")
      ->capture_default_str()
      ->check(finite_number());
  c->add_option("--impulse-spread", a->eval.impulse_spread,
                "Recovery: each trial's impulse times U(1-S, 1+S) (0: the stated impulses)")
      ->capture_default_str()
      ->check(in_range(0, 1));
  c->add_option("--recover-s", a->eval.recover_s, "Recovery: back within tolerance by this long after the impulse [s]")
      ->capture_default_str()
      ->check(interval(0, 3600, "(]"));
  c->add_option("--params", a->params_path, "Model parameter YAML (robustness: evaluate off the training model)");
  c->add_option("--set", a->sets, "NAME=VALUE model parameter override; repeatable");
  c->add_option("--controller-params", a->controller_params,
                "With --lqr-catch or --plan: the model the controller's LQR and plans are designed on, as the controller "
                "service's --params (default Table 2; a policy from rdip make-policy --params FILE: the same FILE)");
  c->add_option("--reward", a->eval.env.reward,
                "The mean reward's Eq. (16): corrected (ERRATA.md, as trained) or printed (to compare with the paper's figure)")
      ->transform(CLI::CheckedTransformer(std::map<std::string, env::RewardForm>{{"corrected", env::RewardForm::kCorrected},
                                                                                 {"printed", env::RewardForm::kPrinted}}));
  auto* lqr_catch = c->add_flag("--lqr-catch", a->eval.lqr_catch,
                                "Evaluate the deployed controller: the policy with the LQR catching near the target (as the "
                                "controller service runs it)");
  for (CLI::Option* o : cli::add_catch_options(*c, a->eval.catch_options, "With --lqr-catch: ")) o->needs(lqr_catch);
  c->add_option("--lqr-q", a->lqr_q,
                "With --lqr-catch: the LQR's six state weights (theta, alpha, beta, theta', alpha', beta'), as the "
                "controller service's --lqr-q")
      ->expected(6)
      ->check(finite_at_least(0))
      ->needs(lqr_catch);
  c->add_option("--lqr-r", a->eval.lqr.r, "With --lqr-catch: the LQR's input weight, as the controller service's --lqr-r")
      ->capture_default_str()
      ->check(above(0))
      ->needs(lqr_catch);
  c->add_option("--lqr-robust", a->eval.lqr.robust_spread,
                "With --lqr-catch: the LQR designed to hold plants with every parameter off by up to +-S (0: on the "
                "model alone), as the controller service's --lqr-robust")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.5))
      ->needs(lqr_catch);
  add_deployed_path_options(*c, a->path);
  auto* plan = c->add_flag("--plan", a->plan,
                           "Plan at run time: the controller (the policy, or with --lqr-catch the deployed one) refined "
                           "at every step by a fresh MPPI plan with itself as the prior, from the state it measures, on "
                           "the nominal model (mpc/planned_controller.h; costly: samples x horizon model and policy "
                           "steps per step)");
  mpc::MppiOptions& m = a->planning;  // the bounds: mpc::MppiOptions::validate()'s
  c->add_option("--plan-samples", m.samples, "With --plan: sampled input sequences per step")
      ->capture_default_str()->check(in_range(2, mpc::MppiOptions::kMaxSamples))->needs(plan);
  c->add_option("--plan-horizon", m.horizon, "With --plan: agent steps planned ahead")
      ->capture_default_str()->check(in_range(1, mpc::MppiOptions::kMaxHorizon))->needs(plan);
  c->add_option("--plan-sigma", m.sigma, "With --plan: noise std on the action (action units)")
      ->capture_default_str()->check(above(0))->needs(plan);
  c->add_option("--plan-temperature", m.temperature, "With --plan: softmax temperature in standard deviations of the scores")
      ->capture_default_str()->check(above(0))->needs(plan);
  c->add_option("--plan-iterations", m.iterations, "With --plan: plan refinements per step")
      ->capture_default_str()->check(in_range(1, mpc::MppiOptions::kMaxIterations))->needs(plan);
  c->add_option("--plan-threads", a->eval.plan_threads, "With --plan: threads planning a step's instances (the result does not depend on it)")
      ->capture_default_str()->check(in_range(1, eval::EvalOptions::kMaxPlanThreads))->needs(plan);
  c->add_option("--param-spread", a->param_spread, "Each parameter times U(1-S, 1+S) per trial (0.1: +-10 %)")->check(interval(0, 1, "[)"))->capture_default_str();
  auto* robust = c->add_flag("--robustness", a->robustness,
                             "Also the matrix and recovery under: nominal, params +-10 %, encoders, latency 1 ms, 2 ms, all combined");
  c->add_option("--min-success", a->min_success, "Exit 4 when any of the 16 cells is below this rate (the main matrix)")
      ->check(in_range(0.0, 1.0));
  c->add_option("--min-reward", a->min_reward, "Exit 4 when the mean reward is below this")->check(finite_at_least(0.0));
  c->add_option("--min-robust-success", a->min_robust_success, "Exit 4 when any cell of any robustness condition is below this rate")
      ->check(in_range(0.0, 1.0))
      ->needs(robust);
  c->callback([a, &exit_code] { exit_code = run_evaluate(*a); });
}

}  // namespace rdip::cli
