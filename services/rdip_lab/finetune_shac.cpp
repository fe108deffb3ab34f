#include "finetune_shac.h"
#include "core/format.h"

#include <cstdio>
#include <fstream>
#include <string>

#include "apg/shac.h"
#include "cli/cli.h"
#include "core/stop_signal.h"
#include "eval/evaluator.h"

namespace rdip::cli {

namespace {
constexpr const char* kWho = "rdip-lab finetune --method shac";
constexpr const char* kHeader =
    "iteration,window_objective,critic_loss,mean_value,actor_grad_norm,episodes_ended,ended_return,validation\n";
}  // namespace

int run_finetune_shac(const FinetuneArgs& a) {
  const std::string state_path = a.out + ".shac", curve_path = a.out + ".csv";
  if (const std::string p = run_files_problem(a, state_path); !p.empty()) return report_error(kWho, p), kBadInput;
  if (a.lqr_catch) return report_error(kWho, "differentiates the policy alone: drop --lqr-catch"), kBadInput;
  if (a.path.encoders || a.path.latency_ms)
    return report_error(kWho, "needs the exact state: drop --encoders and --latency-ms"), kBadInput;
  env::EnvOptions unused;  // --rates and --observer-bandwidth without --encoders are refused, not ignored
  if (Status st = apply_deployed_path(a.path, unused); !st) return report_error(kWho, st.message()), kBadInput;
  auto loaded = policy::Policy::load(a.policy);
  if (!loaded) return report_error(kWho, loaded.message()), kBadInput;
  apg::ShacOptions o;
  o.env.start.at_equilibrium = a.at_equilibrium;
  o.env.start.at_target = a.at_target;
  o.env.start.target_rate = a.target_rate;
  o.env.param_spread = a.param_spread;
  o.envs = a.episodes;
  o.window = a.window;
  o.episode_steps = a.episode_steps;
  o.gamma = a.gamma;
  o.actor_lr = a.actor_lr;
  o.critic_lr = a.critic_lr;
  o.seed = a.es.seed;
  auto created = apg::Shac::create(*loaded, o);
  if (!created) return report_error(kWho, created.message()), kBadInput;
  apg::Shac& shac = *created;
  eval::EvalOptions check;
  check.reward_episodes = a.validate_episodes;
  auto validate = [&] {
    policy::Policy p = shac.policy();
    return eval::mean_return(p, check, a.validate_seed);
  };
  double best = -1e300, kept_validation = -1e300;
  if (a.resume) {
    std::ifstream in(state_path, std::ios::binary);
    if (Status s = shac.load(in); !s) return report_error(kWho, state_path + ": " + s.message()), kBadInput;
    if (!std::filesystem::exists(args_path(a)) && !save_run_options(a))
      return report_error(kWho, "could not write " + args_path(a)), kOutputFailed;
    auto v = validation_of_kept(a, check);
    if (!v) return report_error(kWho, v.message()), kBadInput;
    best = kept_validation = *v;
    if (Status s = cut_curve(curve_path, shac.iteration()); !s) return report_error(kWho, s.message()), kOutputFailed;
  } else {
    auto v = validate();
    if (!v) return report_error(kWho, v.message()), kBadInput;
    best = kept_validation = *v;
    std::ofstream(curve_path) << kHeader << "0,,,,,,," << *v << "\n";
    if (auto s = loaded->save(a.out); !s) return report_error(kWho, s.message()), kOutputFailed;
    if (!save_run_options(a)) return report_error(kWho, "could not write " + args_path(a)), kOutputFailed;
  }
  const int total = a.warmup + a.iterations;
  std::printf("%s %s: %d episodes of %d steps (%g at rest, %g near the target%s), windows of %d steps, gamma %g; "
              "%d critic-only iterations, then %d with the actor at lr %g (critic %g); validation %.1f on %d episodes\n",
              kWho, a.policy.c_str(), a.episodes, a.episode_steps, a.at_equilibrium, a.at_target,
              a.param_spread > 0 ? (", parameters +-" + format_number(a.param_spread)).c_str() : "", a.window, a.gamma,
              a.warmup, a.iterations, a.actor_lr, a.critic_lr, best, a.validate_episodes);
  std::fflush(stdout);
  StopFlag stop;
  StopOnSignal<StopFlag>::install();
  StopOnSignal<StopFlag>::attach(&stop);
  int status = kOk;
  while (shac.iteration() < total && !stop.flag.load()) {
    const bool actor = shac.iteration() >= a.warmup;
    auto it = shac.step(actor);
    if (!it) {
      report_error(kWho, it.message());
      status = kBadInput;
      break;
    }
    std::string validation;
    const bool last = shac.iteration() == total || stop.flag.load();
    if (shac.iteration() % a.validate_every == 0 || last) {
      auto v = validate();
      if (!v) {
        report_error(kWho, v.message());
        status = kBadInput;
        break;
      }
      validation = std::to_string(*v);
      if (actor) best = std::max(best, *v);
      if (actor && (*v >= best || a.keep == "last")) {
        kept_validation = *v;
        char note[256];
        std::snprintf(note, sizeof note,
                      "rdip-lab finetune: short-horizon actor-critic, %d iterations (%d critic-only) of %d episodes x %d "
                      "steps (actor lr %g, critic lr %g, gamma %g, parameter spread %g); validation %.1f",
                      shac.iteration(), a.warmup, a.episodes, a.window, a.actor_lr, a.critic_lr, a.gamma,
                      a.param_spread, *v);
        if (auto s = save_kept(*loaded, shac.policy(), note, a.out); !s)
          return report_error(kWho, s.message()), kOutputFailed;
      }
      if (!save_state_atomically(shac, state_path)) return report_error(kWho, "could not write " + state_path), kOutputFailed;
      std::printf("iteration %5d%s: window %.2f, critic loss %.3f, V %.1f, |g| %.3g, %d ended (return %.1f), "
                  "validation %s\n",
                  it->iteration, actor ? "" : " (critic only)", it->window_objective, it->critic_loss, it->mean_value,
                  it->actor_grad_norm, it->episodes_ended, it->ended_return, validation.c_str());
      std::fflush(stdout);
    }
    std::ofstream(curve_path, std::ios::app) << it->iteration << ',' << it->window_objective << ',' << it->critic_loss
                                             << ',' << it->mean_value << ',' << it->actor_grad_norm << ','
                                             << it->episodes_ended << ',' << it->ended_return << ',' << validation
                                             << "\n";
  }
  StopOnSignal<StopFlag>::detach();
  std::printf("%s after %d iterations: %s (validation %.1f, the best seen %.1f; state %s, curve %s)\n",
              stop.flag.load() ? "stopped" : "done", shac.iteration(), a.out.c_str(), kept_validation, best,
              state_path.c_str(), curve_path.c_str());
  return status;
}

}  // namespace rdip::cli
