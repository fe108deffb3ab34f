#include "train_args.h"

#include <cmath>
#include <csignal>
#include <cstdlib>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "bus/cli.h"
#include "cli/cli.h"
#include "core/binary_io.h"
#include "core/stop_signal.h"
#include "cli/env_options.h"
#include "cli/tqc_options.h"
#include "model/params.h"
#include "plane_launcher.h"
#include "cli/catch_options.h"
#include "cli/option_pairs.h"
#include "trainer/local_trainer.h"
namespace rdip::cli::train {

TrainOptions add_options(CLI::App* c, TrainArgs& a) {
  TrainOptions t;
  c->add_flag("--local", a.local, "Run the whole training in this process (no DDS)");
  c->add_option("--workers", a.workers, "Run the DDS training plane with this many simulation worker processes");
  c->add_flag("--resume", a.resume, "Continue the run in --run-dir from its last checkpoint, with its saved options");
  c->add_option("--run-dir", a.run_dir, "Run directory: progress.csv, checkpoints, policy.rdpol")->required();
  t.steps = c->add_option("--steps", a.steps, "Total environment transitions (may be raised on --resume)")->check(finite_at_least(1))->capture_default_str();
  auto shaping = [&](CLI::Option* o) { t.run_shaping.push_back(o->capture_default_str()); };
  // Sizes are bounded before anything is allocated (issue 27): the bounds are the libraries' own.
  using Train = trainer::TrainConfig;
  shaping(c->add_option("--envs", a.envs, "Environments stepped together")->check(in_range(1, Train::kMaxEnvs)));
  shaping(c->add_option("--seed", a.seed, "Seed of environments (instance k uses seed + k) and agent")
              ->check(whole_number()));
  shaping(c->add_option("--learning-starts", a.learning_starts, "Transitions with uniform random actions before learning")->check(whole_number()));
  shaping(c->add_option("--updates-per-step", a.updates_per_step, "TQC updates per environment transition")->check(interval(0, 64, "(]")));
  shaping(c->add_option("--buffer", a.buffer, "Replay capacity [transitions]")
              ->check(in_range(1, static_cast<double>(Train::kMaxReplayCapacity))));
  shaping(c->add_flag("--prioritized", a.prioritized,
                      "Proportional prioritized replay (Schaul et al. 2016) instead of uniform sampling"));
  auto per = [&](CLI::Option* o) { shaping(o), t.per.push_back(o); };
  per(c->add_option("--per-alpha", a.per_alpha, "With --prioritized: priority exponent alpha, P(i) ~ p_i^alpha")->check(in_range(0, 1)));
  per(c->add_option("--per-beta", a.per_beta, "With --prioritized: importance-sampling exponent beta at the start")->check(in_range(0, 1)));
  per(c->add_option("--per-beta-updates", a.per_beta_updates,
                    "With --prioritized: learner updates over which beta rises linearly to 1")->check(finite_at_least(1)));
  per(c->add_option("--per-eps", a.per_eps, "With --prioritized: p_i = |TD error| + eps")->check(above(0)));
  for (CLI::Option* o : add_tqc_options(*c, a.tqc).all) shaping(o);
  const EnvCliOptions env = add_env_options(*c, a.env);
  for (CLI::Option* o : env.all) shaping(o);
  t.near_target = env.near_target;
  shaping(c->add_option("--init-from", a.init_from,
                        "--local: start from the agent of another run (a run directory or agent.ckpt), "
                        "with an empty replay store (checked at the start; --resume does not read it again); "
                        "or from an exported policy (.rdpol): its actor, fresh critics")
              ->transform([](std::string p) { return std::filesystem::absolute(p).string(); }, "", "absolute path"));
  t.init_log_std = c->add_option("--init-log-std", a.init_log_std,
                                 "With --init-from POLICY.rdpol: the actor's log std to start from (the file has none)")->check(as_float(in_range(-20, 2)));
  shaping(t.init_log_std);
  shaping(c->add_option("--actor-freeze", a.actor_freeze,
                        "--local: the first N updates train the critics only (fresh critics for a loaded policy)")->check(whole_number()));
  // Absolute, so that the saved command resumes from any directory.
  shaping(c->add_option("--demos", a.demos,
                        "--local: demonstrations files (rdip-lab demos) mixed into every minibatch; read again on --resume")
              ->delimiter(',')
              ->transform([](std::string p) { return std::filesystem::absolute(p).string(); }, "", "absolute path"));
  t.demo_fraction = c->add_option("--demo-fraction", a.demo_fraction,
                                  "With --demos: fraction of each minibatch drawn from the demonstrations")->check(interval(0, 1, "()"));
  shaping(t.demo_fraction);
  t.bc_weight = c->add_option("--bc-weight", a.tqc.bc_weight,
                              "With --demos: behaviour cloning toward them in the actor's loss, times the critics' "
                              "mean |Q| (TD3+BC's scale; summed over the batch, so it grows with --demo-fraction; 0: off)")->check(as_float(finite_at_least(0)));
  shaping(t.bc_weight);
  shaping(c->add_flag("--lqr-catch", a.lqr_catch,
                      "Train the deployed controller: the LQR acts wherever it would catch the "
                      "pendulums near the target (the controller service's rule); the policy learns to get there"));
  for (CLI::Option* o : cli::add_catch_options(*c, a.catching, "With --lqr-catch: ")) t.run_shaping.push_back(o), t.catching.push_back(o);
  CLI::Option* targets = c->add_option("--catch-targets", a.catch_targets,
                                       "With --lqr-catch: the target EPs the catch acts for, e.g. 3 (toward the others the "
                                       "policy acts alone)")->check(in_range(0, 3))
                             ->delimiter(',');
  shaping(targets), t.catching.push_back(targets);
  t.checkpoint_every = c->add_option("--checkpoint-every", a.checkpoint_every, "Seconds between checkpoints (with --workers: the buffer's snapshots; the learner's, at most 60)")->check(positive())->capture_default_str();
  t.progress_every = c->add_option("--progress-every", a.progress_every, "Seconds between progress lines")->check(positive())->capture_default_str();
  t.update_threads = c->add_option("--update-threads", a.update_threads,
                                   "Threads of each TQC update, the critics side by side (the same result on any count; "
                                   "with --workers: the learner's)")
                         ->check(in_range(1, trainer::TrainConfig::kMaxUpdateThreads))->capture_default_str();
  t.bus = bus::add_launch_bus_options(*c, a.bus, "With --workers: ");
  t.plane = t.bus;
  t.plane.push_back(c->add_option("--publish-every", a.publish_every, "With --workers: learner updates per policy version")
                        ->check(finite_at_least(1)));
  shaping(t.plane.back());
  return t;
}

Result<trainer::TrainConfig> to_config(const TrainArgs& a) {
  trainer::TrainConfig c;
  c.run_dir = a.run_dir;
  c.total_steps = a.steps;
  c.num_envs = a.envs;
  c.learning_starts = a.learning_starts;
  c.updates_per_step = a.updates_per_step;
  c.replay_capacity = a.buffer;
  c.per.enabled = a.prioritized;
  c.per.alpha = a.per_alpha;
  c.per.beta0 = a.per_beta;
  c.per.beta_updates = a.per_beta_updates;
  c.per.eps = a.per_eps;
  c.checkpoint_every_s = a.checkpoint_every;
  c.progress_every_s = a.progress_every;
  c.update_threads = a.update_threads;
  c.env.seed = a.seed;
  if (Status s = apply_env(a.env, c.env); !s) return Error{s.message()};
  c.init_from = a.init_from;
  c.demos = a.demos;
  c.demo_fraction = a.demo_fraction;
  c.lqr_catch = a.lqr_catch;
  c.catch_options = a.catching;
  c.catch_targets = a.catch_targets;
  c.tqc = a.tqc;  // obs_size and act_size are left for the trainer to fill in
  c.tqc.seed = a.seed;
  c.init_log_std = a.init_log_std;
  c.actor_freeze = a.actor_freeze;
  // A checkpoint brings its own spread and alpha: these would do nothing.
  const bool from_checkpoint = !a.init_from.empty() && std::filesystem::path(a.init_from).extension() != ".rdpol";
  if (from_checkpoint && a.init_log_std != trainer::TrainConfig{}.init_log_std)
    return Error{"--init-log-std is for --init-from POLICY.rdpol (a checkpoint brings the actor's own)"};
  if (from_checkpoint && a.tqc.initial_alpha != tqc::TqcOptions{}.initial_alpha)
    return Error{"--initial-alpha does nothing with --init-from a checkpoint (it brings its own alpha)"};
  if (!a.tqc.learn_alpha && !a.tqc.target_entropy_auto)
    return Error{"--target-entropy does nothing with --fixed-alpha (alpha is not tuned)"};
  return c;
}

Result<TrainArgs> saved_args(const std::string& run_dir) {
  const std::string path = (std::filesystem::path(run_dir) / kArgsFile).string();
  std::ifstream in(path);
  if (!in) return Error{"nothing to resume: cannot read '" + path + "'"};
  std::vector<std::string> argv;
  for (std::string line; std::getline(in, line);) argv.push_back(line);
  TrainArgs a;
  CLI::App app;
  add_options(&app, a);
  std::vector<std::string> reversed(argv.rbegin(), argv.rend());  // CLI11 parses a reversed vector
  try {
    app.parse(reversed);
  } catch (const CLI::ParseError& e) {
    return Error{path + ": " + e.what()};
  }
  // save_args names the rate estimate of every run through the encoders; a run saved without
  // one predates the observer's default and ran with the backward difference.
  if (a.env.encoders && a.env.rates.empty()) a.env.rates = env::rate_estimate_name(env::RateEstimate::kDifference);
  return a;
}

Status save_args(const std::string& run_dir, const std::vector<std::string>& argv, const TrainArgs& a) {
  std::error_code ec;
  std::filesystem::create_directories(run_dir, ec);
  std::string text;
  for (const auto& s : argv)
    if (s != "--resume") text += s + "\n";
  if (a.env.encoders && a.env.rates.empty()) text += std::string("--rates\n") + env::rate_estimate_name(env::rig_encoders().rates) + "\n";
  const Status s = write_text_atomically((std::filesystem::path(run_dir) / kArgsFile).string(), text);
  return s ? Status::Ok() : Status(Error{"cannot write " + std::string(kArgsFile) + " in '" + run_dir + "': " + s.message()});
}

PlaneLaunch to_launch(const TrainArgs& a) {
  PlaneLaunch l;
  l.workers = a.workers, l.resume = a.resume, l.run_dir = a.run_dir, l.bus = a.bus;
  l.steps = a.steps, l.envs = a.envs, l.seed = a.seed;
  l.learning_starts = a.learning_starts, l.updates_per_step = a.updates_per_step, l.buffer = a.buffer;
  l.prioritized = a.prioritized, l.per_alpha = a.per_alpha, l.per_beta = a.per_beta;
  l.per_beta_updates = a.per_beta_updates, l.per_eps = a.per_eps;
  l.tqc = a.tqc;
  l.env = a.env;
  l.checkpoint_every = a.checkpoint_every, l.progress_every = a.progress_every;
  l.publish_every = a.publish_every;
  l.update_threads = a.update_threads;
  l.lqr_catch = a.lqr_catch, l.catching = a.catching, l.catch_targets = a.catch_targets;
  return l;
}

std::string cross_option_problem(const TrainArgs& a) {
  for (const auto& [name, layers] : {std::pair{"--actor-hidden", a.tqc.actor_hidden.size()}, {"--critic-hidden", a.tqc.critic_hidden.size()}})
    if (layers > static_cast<std::size_t>(tqc::TqcOptions::kMaxHiddenLayers))
      return std::string(name) + ": at most " + std::to_string(tqc::TqcOptions::kMaxHiddenLayers) + " layers, got " +
             std::to_string(layers);
  if (std::string p = drop_problem(a.tqc.quantiles_to_drop, a.tqc.n_quantiles); !p.empty()) return p;
  if (a.buffer < a.tqc.batch_size)
    return "--buffer (" + std::to_string(a.buffer) + ") must be at least --batch (" + std::to_string(a.tqc.batch_size) + ")";
  if (std::string p = start_shares_problem(a.env.start_at_equilibrium, a.env.start_at_target); !p.empty()) return p;
  // The freeze counts the agent's updates from 0: a policy file's fresh agent, not a checkpoint's.
  if (a.actor_freeze > 0 && std::filesystem::path(a.init_from).extension() != ".rdpol")
    return "--actor-freeze takes effect only with --init-from POLICY.rdpol";
  if (!a.demos.empty() && a.prioritized) return "--demos are mixed into uniform replay only, not with --prioritized";
  return "";
}

}  // namespace rdip::cli::train
