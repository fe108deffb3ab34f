#include "finetune_command.h"
#include "core/format.h"

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "apg/apg.h"
#include "core/binary_io.h"
#include "cli/cli.h"
#include "cli/deployed_path.h"
#include "finetune_args.h"
#include "finetune_shac.h"
#include "cli/option_pairs.h"
#include "core/stop_signal.h"
#include "es/es.h"
#include "eval/evaluator.h"
#include "policy/policy.h"

namespace rdip::cli {

namespace {

constexpr const char* kWho = "rdip-lab finetune";

// The deployed controller or the policy alone, on the given episodes.
eval::EvalOptions objective_options(const FinetuneArgs& a, int episodes, int steps, double at_equilibrium) {
  eval::EvalOptions o;
  o.lqr_catch = a.lqr_catch;
  o.reward_episodes = episodes;
  o.env.episode_steps = steps;
  o.env.start.at_equilibrium = at_equilibrium;
  return o;
}

int run_finetune(const FinetuneArgs& a) {
  if (a.method == "shac") return run_finetune_shac(a);
  const std::string state_path = a.out + ".es", curve_path = a.out + ".csv";
  if (const std::string p = run_files_problem(a, state_path); !p.empty()) return report_error(kWho, p), kBadInput;
  if (a.method == "apg" && a.lqr_catch)
    return report_error(kWho, "--method apg differentiates the policy alone: drop --lqr-catch"), kBadInput;
  auto loaded = policy::Policy::load(a.policy);
  if (!loaded) return report_error(kWho, loaded.message()), kBadInput;
  eval::EvalOptions train = objective_options(a, a.episodes, a.episode_steps, a.at_equilibrium);
  if (Status s = apply_deployed_path(a.path, train.env); !s) return report_error(kWho, s.message()), kBadInput;
  train.env.param_spread = a.param_spread;
  train.env.start.at_target = a.at_target;
  train.env.start.target_rate = a.target_rate;
  // Validation: the evaluator's mean reward (Eq. 15 starts, 10 s), on episodes of its own,
  // through the training's sensing path (encoders, latency) on Table 2.
  eval::EvalOptions check = objective_options(a, a.validate_episodes, 1000, 0.0);
  if (Status s = apply_deployed_path(a.path, check.env); !s) return report_error(kWho, s.message()), kBadInput;
  if (auto p = train.validate(); !p.empty()) return report_error(kWho, join_problems(p)), kBadInput;
  apg::RolloutOptions rollout;  // --method apg's episodes: the same as ES's
  rollout.env = train.env;
  rollout.episodes = a.episodes;
  rollout.horizon = a.episode_steps;
  rollout.adjoint_clip = a.adjoint_clip;
  rollout.threads = a.es.threads;
  if (a.method == "apg")
    if (auto p = rollout.validate(); !p.empty()) return report_error(kWho, "--method apg: " + join_problems(p)), kBadInput;
  std::vector<policy::Policy> workers(static_cast<std::size_t>(a.es.threads), *loaded);
  auto created = es::Es::create(policy::get_params(*loaded), a.es);
  if (!created) return report_error(kWho, created.message()), kBadInput;
  es::Es& opt = *created;
  double best = -1e300, kept_validation = -1e300;  // the best validation seen; that of the policy in OUT
  if (a.resume) {
    std::ifstream in(state_path, std::ios::binary);
    if (Status s = opt.load(in); !s) return report_error(kWho, state_path + ": " + s.message()), kBadInput;
    if (!std::filesystem::exists(args_path(a)) && !save_run_options(a))
      return report_error(kWho, "could not write " + args_path(a)), kOutputFailed;
    auto v = validation_of_kept(a, check);
    if (!v) return report_error(kWho, v.message()), kBadInput;
    best = kept_validation = *v;
    if (Status s = cut_curve(curve_path, opt.iteration()); !s) return report_error(kWho, s.message()), kOutputFailed;
  }
  auto validate = [&](const std::vector<float>& theta) -> Result<double> {
    policy::set_params(workers[0], theta);
    return eval::mean_return(workers[0], check, a.validate_seed);
  };
  if (!a.resume) {
    auto v = validate(opt.params());
    if (!v) return report_error(kWho, v.message()), kBadInput;
    best = kept_validation = *v;
    std::ofstream(curve_path) << "iteration,mean_score,best_score,worst_score,gradient_norm,step_norm,validation\n"
                              << "0,,,,,," << *v << "\n";
    if (auto s = loaded->save(a.out); !s) return report_error(kWho, s.message()), kOutputFailed;
    if (!save_run_options(a)) return report_error(kWho, "could not write " + args_path(a)), kOutputFailed;
  }
  const std::string method = a.method == "apg" ? "analytic gradient" + (a.adjoint_clip > 0 ? " (adjoint clip " + std::to_string(a.adjoint_clip) + ")" : std::string())
                                               : std::to_string(a.es.pairs) + " pairs, sigma " + format_number(a.es.sigma);
  std::printf("rdip-lab finetune %s: %s, lr %g, anchor %g, %d episodes of %d steps (%g at rest, %g near the target%s%s%s), %s; "
              "validation %.1f on %d episodes%s\n",
              a.policy.c_str(), method.c_str(), a.es.lr, a.es.anchor_decay, a.episodes, a.episode_steps,
              a.at_equilibrium, a.at_target, a.path.encoders ? (std::string(", encoders, rates by the ") + env::rate_estimate_name(train.env.encoders.rates)).c_str() : "",
              a.path.latency_ms ? (", latency " + std::to_string(a.path.latency_ms) + " ms").c_str() : "",
              a.param_spread > 0 ? (", parameters +-" + format_number(a.param_spread)).c_str() : "",
              a.lqr_catch ? "deployed (--lqr-catch)" : "the policy alone", best, a.validate_episodes,
              a.path.encoders || a.path.latency_ms ? " (on the same sensing path, Table 2)" : "");
  std::fflush(stdout);
  const es::Objective objective = [&](int w, const std::vector<float>& theta, std::uint64_t seed) {
    policy::Policy& p = workers[static_cast<std::size_t>(w)];
    policy::set_params(p, theta);
    return eval::mean_return(p, train, seed);
  };
  const es::GradientObjective gradient = [&](const std::vector<float>& theta,
                                             std::uint64_t seed) -> Result<es::ScoreGradient> {
    policy::set_params(workers[0], theta);
    auto g = apg::return_gradient(workers[0], rollout, seed);
    if (!g) return Error{g.message()};
    return es::ScoreGradient{g->mean_return, std::move(g->gradient)};
  };
  StopFlag stop;
  StopOnSignal<StopFlag>::install();
  StopOnSignal<StopFlag>::attach(&stop);
  int status = kOk;
  while (opt.iteration() < a.iterations && !stop.flag.load()) {
    auto it = a.method == "apg" ? opt.step_gradient(gradient) : opt.step(objective);
    if (!it) {
      report_error(kWho, it.message());
      status = kBadInput;
      break;
    }
    std::string validation;
    const bool last = opt.iteration() == a.iterations || stop.flag.load();
    if (opt.iteration() % a.validate_every == 0 || last) {
      auto v = validate(opt.params());
      if (!v) {
        report_error(kWho, v.message());
        status = kBadInput;
        break;
      }
      validation = std::to_string(*v);
      best = std::max(best, *v);
      if (*v >= best || a.keep == "last") {
        kept_validation = *v;
        policy::Policy kept = *loaded;
        policy::set_params(kept, opt.params());
        char note[256];
        if (a.method == "apg")
          std::snprintf(note, sizeof note,
                        "rdip-lab finetune: analytic policy gradient, %d iterations of %d episodes x %d steps (lr %g, "
                        "anchor %g, adjoint clip %g), alone; validation %.1f",
                        opt.iteration(), a.episodes, a.episode_steps, a.es.lr, a.es.anchor_decay, a.adjoint_clip, *v);
        else
          std::snprintf(note, sizeof note,
                        "rdip-lab finetune: evolution strategies, %d iterations of %d pairs (sigma %g, lr %g, anchor %g), "
                        "%s; validation %.1f",
                        opt.iteration(), a.es.pairs, a.es.sigma, a.es.lr, a.es.anchor_decay,
                        a.lqr_catch ? "deployed" : "alone", *v);
        if (auto s = save_kept(*loaded, std::move(kept), note, a.out); !s)
          return report_error(kWho, s.message()), kOutputFailed;
      }
      if (!save_state_atomically(opt, state_path)) return report_error(kWho, "could not write " + state_path), kOutputFailed;
    }
    std::ofstream(curve_path, std::ios::app) << it->iteration << ',' << it->mean_score << ',' << it->best_score << ','
                                             << it->worst_score << ',' << it->gradient_norm << ',' << it->step_norm
                                             << ',' << validation << "\n";
    std::printf("iteration %4d: score %.1f (%.1f .. %.1f), |g| %.3g, step %.3g%s%s\n", it->iteration, it->mean_score,
                it->worst_score, it->best_score, it->gradient_norm, it->step_norm,
                validation.empty() ? "" : ", validation ", validation.c_str());
    std::fflush(stdout);
  }
  StopOnSignal<StopFlag>::detach();
  std::printf("%s after %d iterations: %s (validation %.1f, the best seen %.1f; state %s, curve %s)\n",
              stop.flag.load() ? "stopped" : "done", opt.iteration(), a.out.c_str(), kept_validation, best,
              state_path.c_str(), curve_path.c_str());
  return status;
}

// FinetuneArgs::run_options from the parsed command line.
std::vector<RunOption> finetune_run_options(const CLI::App& c, const FinetuneArgs& a) {
  std::vector<RunOption> out = run_options_of(c, {"--resume", "--iterations", "--threads", "--out", "policy"});
  // Through the encoders the rate estimate resolved, so that a later default is not resumed.
  for (RunOption& r : out)
    if (r.name == "--rates" && a.path.encoders && a.path.rates.empty())
      r.value = env::rate_estimate_name(env::rig_encoders().rates);
  // The start policy by its content (its path may be given from another directory).
  std::ifstream in(a.policy, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  char sum[32];
  std::snprintf(sum, sizeof sum, "fnv1a %016llx", static_cast<unsigned long long>(fnv1a(bytes.data(), bytes.size())));
  out.push_back({"start-policy", sum, true});
  std::sort(out.begin(), out.end(), [](const auto& x, const auto& y) { return x.name < y.name; });
  return out;
}

}  // namespace

void add_finetune_command(CLI::App& app, int& exit_code) {
  auto a = std::make_shared<FinetuneArgs>();
  CLI::App* c = app.add_subcommand(
      "finetune", "Fine-tune a policy on its closed-loop return: evolution strategies, its exact gradient, or SHAC");
  c->footer("Writes OUT (the best policy by the validation reward so far), OUT.es (the optimiser's state, for "
            "--resume; OUT.shac with --method shac), OUT.args (the run's options) and OUT.csv (the curve). SIGINT or SIGTERM stops after the current iteration. Exit status: 0 "
            "done or stopped; 2 bad input (one line on stderr); 1 a file could not be written.");
  es::EsOptions& o = a->es;
  o.threads = 2;
  c->add_option("policy", a->policy, "The policy to start from (.rdpol)")->required();
  c->add_option("--out", a->out, "Policy file to write (must not exist, unless --resume)")->required();
  c->add_flag("--resume", a->resume,
              "Continue the run whose state is OUT.es (the parameters, the start, Adam's moments and the iteration) "
              "or OUT.shac, with the run's options (saved in OUT.args and checked; only --iterations and --threads "
              "may change): the run an uninterrupted one would have been");
  // The bounds are those of es::EsOptions, apg::RolloutOptions, apg::ShacOptions and
  // eval::EvalOptions::validate() (the episodes: reward_episodes), checked here so that the message
  // names the flag.
  c->add_option("--iterations", a->iterations, "Iterations to run in all (a resumed run counts the earlier ones)")
      ->capture_default_str()
      ->check(finite_at_least(1));
  c->add_option("--method", a->method,
                "es: evolution strategies (antithetic pairs on common episodes); apg: the exact gradient of the "
                "return through the model and the network (libs/apg; the policy alone, the exact state); shac: "
                "that gradient over short windows with a learned value at their ends (state in OUT.shac)")
      ->check(CLI::IsMember({"es", "apg", "shac"}))->capture_default_str();
  c->add_option("--adjoint-clip", a->adjoint_clip,
                "With --method apg: cap on each episode's adjoint |dJ/dx| (0: the exact gradient)")
      ->capture_default_str()
      ->check(finite_at_least(0));
  c->add_option("--window", a->window, "With --method shac: agent steps per update")
      ->capture_default_str()
      ->check(finite_at_least(1));
  c->add_option("--warmup", a->warmup, "With --method shac: critic-only iterations before the actor learns")
      ->capture_default_str()
      ->check(finite_at_least(0));
  c->add_option("--actor-lr", a->actor_lr, "With --method shac: Adam's step on the actor")
      ->capture_default_str()
      ->check(finite_at_least(0));
  c->add_option("--critic-lr", a->critic_lr, "With --method shac: Adam's step on the critic")
      ->capture_default_str()
      ->check(above(0));
  c->add_option("--gamma", a->gamma, "With --method shac: discount of the windows' returns and the critic's values")
      ->capture_default_str()
      ->check(interval(0, 1, "(]"));
  c->add_option("--pairs", o.pairs, "Antithetic pairs of perturbations per iteration")
      ->capture_default_str()
      ->check(in_range(1, es::EsOptions::kMaxPairs));
  c->add_option("--sigma", o.sigma, "Std of the parameter perturbation")->capture_default_str()->check(above(0));
  c->add_option("--lr", o.lr, "Adam's step on the parameters")->capture_default_str()->check(above(0));
  c->add_option("--anchor-decay", o.anchor_decay, "Pull toward the start policy's parameters (0: none)")
      ->capture_default_str()
      ->check(finite_at_least(0));
  c->add_option("--threads", o.threads, "Workers evaluating perturbations at once")
      ->capture_default_str()
      ->check(in_range(1, 256));
  c->add_option("--seed", o.seed, "Seed of the perturbations and of the training episodes")
      ->capture_default_str()
      ->check(whole_number());
  c->add_option("--episodes", a->episodes, "Episodes per evaluation (the same for every perturbation of an iteration)")
      ->capture_default_str()
      ->check(in_range(1, 10000000));
  c->add_option("--episode-steps", a->episode_steps, "Agent steps per training episode (10 ms each)")
      ->capture_default_str()
      ->check(finite_at_least(1));
  c->add_option("--start-at-equilibrium", a->at_equilibrium,
                "Share of the training episodes that start at rest near a random equilibrium (the matrix's starts)")
      ->capture_default_str()
      ->check(in_range(0, 1));
  c->add_option("--start-at-target", a->at_target,
                "Share of the training episodes that start near their own target (holds and recoveries)")
      ->capture_default_str()
      ->check(in_range(0, 1));
  c->add_option("--target-start-rate", a->target_rate,
                "With --start-at-target: rates within +- this [rad/s] (the evaluator's impulses are 4 and 6)")
      ->capture_default_str()
      ->check(finite_at_least(0));
  c->add_flag("--lqr-catch", a->lqr_catch, "Optimise the deployed controller (the policy with the LQR catch)");
  add_deployed_path_options(*c, a->path);
  c->add_option("--param-spread", a->param_spread,
                "Training episodes: each parameter times U(1-S, 1+S) per episode (0.1: +-10 %; validation keeps Table 2)")
      ->capture_default_str()
      ->check(interval(0, 1, "[)"));
  c->add_option("--keep", a->keep,
                "Which iterate OUT holds: best (the best validation so far) or last (the last validated one, e.g. "
                "when the training episodes are not the validation's)")
      ->check(CLI::IsMember({"best", "last"}))->capture_default_str();
  c->add_option("--validate-every", a->validate_every, "Iterations between validations (and state saves)")
      ->capture_default_str()
      ->check(finite_at_least(1));
  c->add_option("--validate-episodes", a->validate_episodes,
                "Eq. (15) episodes of 10 s of the validation reward (their own seed; through the training's "
                "--encoders and --latency-ms, on Table 2)")
      ->capture_default_str()
      ->check(in_range(1, 10000000));
  c->callback([a, c, &exit_code] {
    // An option of another method is refused, not ignored.
    const std::vector<std::pair<const char*, std::vector<std::string>>> only = {
        {"--pairs", {"es"}},       {"--sigma", {"es"}},       {"--lr", {"es", "apg"}},   {"--anchor-decay", {"es", "apg"}},
        {"--threads", {"es", "apg"}}, {"--adjoint-clip", {"apg"}}, {"--window", {"shac"}}, {"--warmup", {"shac"}},
        {"--actor-lr", {"shac"}},  {"--critic-lr", {"shac"}}, {"--gamma", {"shac"}}};
    for (const auto& [name, methods] : only)
      if (c->get_option(name)->count() > 0 && std::find(methods.begin(), methods.end(), a->method) == methods.end()) {
        std::string with;
        for (const auto& m : methods) with += (with.empty() ? "" : " or ") + m;
        report_error(kWho, std::string(name) + " takes effect only with --method " + with + ", not " + a->method);
        exit_code = kBadInput;
        return;
      }
    if (const std::string p = start_shares_problem(a->at_equilibrium, a->at_target); !p.empty()) {
      report_error(kWho, p);
      exit_code = kBadInput;
      return;
    }
    a->run_options = finetune_run_options(*c, *a);
    exit_code = run_finetune(*a);
  });
}

}  // namespace rdip::cli
