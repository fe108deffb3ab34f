#include "train_command.h"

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
#include "cli.h"
#include "core/binary_io.h"
#include "core/stop_signal.h"
#include "deployed_path.h"
#include "model/params.h"
#include "plane_launcher.h"
#include "shared/catch_options.h"
#include "shared/option_pairs.h"
#include "trainer/local_trainer.h"

namespace rdip::cli {

namespace {

constexpr const char* kWho = "rdip train";
constexpr const char* kArgsFile = "train_args.txt";

// The command line as given; to_config() turns it into a TrainConfig.
struct TrainArgs {
  bool local = false;
  int workers = 0;
  bool resume = false;
  std::string run_dir;
  std::int64_t steps = trainer::TrainConfig{}.total_steps;
  int envs = trainer::TrainConfig{}.num_envs;
  std::uint64_t seed = 0;
  std::int64_t learning_starts = trainer::TrainConfig{}.learning_starts;
  double updates_per_step = trainer::TrainConfig{}.updates_per_step;
  std::int64_t buffer = trainer::TrainConfig{}.replay_capacity;
  bool prioritized = false;
  double per_alpha = replay::PriorityOptions{}.alpha;
  double per_beta = replay::PriorityOptions{}.beta0;
  std::int64_t per_beta_updates = replay::PriorityOptions{}.beta_updates;
  double per_eps = replay::PriorityOptions{}.eps;
  int batch = tqc::TqcOptions{}.batch_size;
  std::vector<int> actor_hidden = tqc::TqcOptions{}.actor_hidden;
  std::vector<int> critic_hidden = tqc::TqcOptions{}.critic_hidden;
  int critics = tqc::TqcOptions{}.n_critics;
  int quantiles = tqc::TqcOptions{}.n_quantiles;
  int drop = tqc::TqcOptions{}.quantiles_to_drop;
  float lr = tqc::TqcOptions{}.actor_lr;
  float actor_lr = 0;  // 0: --lr
  bool fixed_alpha = false;
  float gamma = tqc::TqcOptions{}.gamma;
  float tau = tqc::TqcOptions{}.tau;
  std::string target_entropy = "auto";
  std::string ep_encoding = "scalar";
  std::string reward = "corrected";
  double rate_scale = 1.0;
  double max_arm_speed = env::Limits{}.max_arm_speed;
  double start_at_equilibrium = env::StartDistribution{}.at_equilibrium;
  double start_at_target = env::StartDistribution{}.at_target;
  double target_start_angle = env::StartDistribution{}.target_angle;
  double target_start_rate = env::StartDistribution{}.target_rate;
  std::string init_from;
  float init_log_std = trainer::TrainConfig{}.init_log_std;
  std::int64_t actor_freeze = 0;
  float initial_alpha = tqc::TqcOptions{}.initial_alpha;
  std::vector<std::string> demos;
  double demo_fraction = trainer::TrainConfig{}.demo_fraction;
  float bc_weight = tqc::TqcOptions{}.bc_weight;
  bool lqr_catch = false;
  control::PolicyControllerOptions catching;
  std::vector<int> catch_targets = trainer::TrainConfig{}.catch_targets;
  int fixed_target = env::EnvOptions{}.fixed_target;
  // Domain randomisation / the deployed path (libs/env: encoders, latency_steps, param_spread).
  bool encoders = false;
  std::string rates;  // with --encoders; empty: the bridge's default (the observer)
  int latency_ms = 0;
  double param_spread = 0;
  int episode_steps = env::EnvOptions{}.episode_steps;
  std::string params_path;
  std::vector<std::string> sets;
  double checkpoint_every = trainer::TrainConfig{}.checkpoint_every_s;
  double progress_every = trainer::TrainConfig{}.progress_every_s;
  // The DDS training plane (--workers) only.
  int domain = 0;
  std::string discovery_server;
  std::string security_dir;  // DDS-Security folder; the services join as its training roles
  int publish_every = 100;
};

struct TrainOptions {
  CLI::Option* steps = nullptr;
  CLI::Option* checkpoint_every = nullptr;
  CLI::Option* progress_every = nullptr;
  CLI::Option* domain = nullptr;
  CLI::Option* discovery_server = nullptr;
  CLI::Option* security = nullptr;
  std::vector<CLI::Option*> run_shaping;  // options a resumed run takes from its saved command
  std::vector<CLI::Option*> per;          // --per-*: only with --prioritized
  std::vector<CLI::Option*> catching;     // --catch-*: only with --lqr-catch
  CLI::Option* demo_fraction = nullptr;    // only with --demos
  CLI::Option* bc_weight = nullptr;        // only with --demos
  std::vector<CLI::Option*> near_target;   // --target-start-*: only with --start-at-target
  CLI::Option* init_log_std = nullptr;     // only with --init-from
  std::vector<CLI::Option*> plane;         // --domain, --discovery-server, --publish-every: only with --workers
};

TrainOptions add_options(CLI::App* c, TrainArgs& a) {
  TrainOptions t;
  c->add_flag("--local", a.local, "Run the whole training in this process (no DDS)");
  c->add_option("--workers", a.workers, "Run the DDS training plane with this many simulation worker processes");
  c->add_flag("--resume", a.resume, "Continue the run in --run-dir from its last checkpoint, with its saved options");
  c->add_option("--run-dir", a.run_dir, "Run directory: progress.csv, checkpoints, policy.rdpol")->required();
  t.steps = c->add_option("--steps", a.steps, "Total environment transitions (may be raised on --resume)")->check(finite_at_least(1))->capture_default_str();
  auto shaping = [&](CLI::Option* o) { t.run_shaping.push_back(o->capture_default_str()); };
  // Sizes are bounded before anything is allocated (issue 27): the bounds are the libraries' own.
  using Tqc = tqc::TqcOptions;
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
  shaping(c->add_option("--batch", a.batch, "Minibatch size")->check(in_range(1, Tqc::kMaxBatch)));
  shaping(c->add_option("--actor-hidden", a.actor_hidden, "Actor hidden layer sizes, e.g. 256,256")
              ->check(in_range(1, Tqc::kMaxLayerSize))->delimiter(','));
  shaping(c->add_option("--critic-hidden", a.critic_hidden, "Critic hidden layer sizes, e.g. 256,256")
              ->check(in_range(1, Tqc::kMaxLayerSize))->delimiter(','));
  shaping(c->add_option("--critics", a.critics, "Number of critics N")->check(in_range(1, Tqc::kMaxCritics)));
  shaping(c->add_option("--quantiles", a.quantiles, "Quantiles per critic M")->check(in_range(1, Tqc::kMaxQuantiles)));
  shaping(c->add_option("--drop", a.drop, "Top quantiles dropped per critic d")->check(finite_at_least(0)));
  shaping(c->add_option("--lr", a.lr, "Learning rate of actor (unless --actor-lr), critics and entropy coefficient")->check(as_float(above(0))));
  shaping(c->add_option("--actor-lr", a.actor_lr,
                        "--local: the actor's learning rate, where it should differ from --lr (0: --lr)")->check(as_float(finite_at_least(0))));
  shaping(c->add_option("--gamma", a.gamma, "Discount")->check(as_float(interval(0, 1, "()"))));
  shaping(c->add_option("--tau", a.tau, "Polyak factor of the target critics")->check(as_float(interval(0, 1, "(]"))));
  shaping(c->add_option("--target-entropy", a.target_entropy,
                        "Entropy the automatic coefficient aims for: a number, or auto (-dim(A) = -1)"));
  shaping(c->add_option("--ep-encoding", a.ep_encoding, "Target EP in the observation: scalar (Eq. 13 as printed) or onehot")
              ->check(CLI::IsMember({"scalar", "onehot"})));
  shaping(c->add_option("--reward", a.reward, "Eq. (16) corrected (ERRATA.md) or printed")
              ->check(CLI::IsMember({"corrected", "printed"})));
  shaping(c->add_option("--rate-scale", a.rate_scale, "Factor on the rates in the observation")->check(above(0)));
  shaping(c->add_option("--max-arm-speed", a.max_arm_speed, "Arm speed limit that terminates an episode [rad/s]; 0 disables")->check(finite_at_least(0)));
  shaping(c->add_option("--start-at-equilibrium", a.start_at_equilibrium,
                        "Fraction of episodes that start at rest near a random equilibrium instead of Eq. (15)")->check(in_range(0, 1)));
  shaping(c->add_option("--start-at-target", a.start_at_target,
                        "Fraction of episodes that start near their own target (a hold), within "
                        "--target-start-angle and --target-start-rate")->check(in_range(0, 1)));
  t.near_target = {c->add_option("--target-start-angle", a.target_start_angle, "With --start-at-target: angle range [rad]")->check(finite_at_least(0)),
                   c->add_option("--target-start-rate", a.target_start_rate, "With --start-at-target: rate range [rad/s]")->check(finite_at_least(0))};
  for (CLI::Option* o : t.near_target) shaping(o);
  shaping(c->add_option("--fixed-target", a.fixed_target,
                        "Train toward this EP (0..3) only, for experiments; -1: a random EP every episode")->check(in_range(-1, 3)));
  shaping(c->add_flag("--encoders", a.encoders,
                      "Observe through the rig's encoders (20000/8192/4096 counts, the bridge's rate estimator)"));
  shaping(c->add_option("--rates", a.rates,
                        "With --encoders: the bridge's rate estimate, observer (the default, as the bridge's), "
                        "difference or compensated"));
  shaping(c->add_option("--latency-ms", a.latency_ms, "The new action takes effect this many ms into each 10 ms step"));
  shaping(c->add_option("--param-spread", a.param_spread,
                        "Domain randomisation: each parameter times U(1-S, 1+S) per episode (0.1: +-10 %)")->check(interval(0, 1, "[)")));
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
  shaping(c->add_option("--initial-alpha", a.initial_alpha, "Entropy coefficient to start from")->check(as_float(above(0))));
  shaping(c->add_flag("--fixed-alpha", a.fixed_alpha,
                      "--local: keep the entropy coefficient where it starts (--initial-alpha, or a checkpoint's own; no automatic tuning)"));
  // Absolute, so that the saved command resumes from any directory.
  shaping(c->add_option("--demos", a.demos,
                        "--local: demonstrations files (rdip demos) mixed into every minibatch; read again on --resume")
              ->delimiter(',')
              ->transform([](std::string p) { return std::filesystem::absolute(p).string(); }, "", "absolute path"));
  t.demo_fraction = c->add_option("--demo-fraction", a.demo_fraction,
                                  "With --demos: fraction of each minibatch drawn from the demonstrations")->check(interval(0, 1, "()"));
  shaping(t.demo_fraction);
  t.bc_weight = c->add_option("--bc-weight", a.bc_weight,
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
  shaping(c->add_option("--episode-steps", a.episode_steps, "Agent steps per episode (10 ms each)")->check(finite_at_least(1)));
  shaping(c->add_option("--params", a.params_path, "Model parameter YAML (over Table 2)")
              ->transform([](std::string p) { return std::filesystem::absolute(p).string(); }, "", "absolute path"));
  shaping(c->add_option("--set", a.sets, "NAME=VALUE model parameter override; repeatable"));
  t.checkpoint_every = c->add_option("--checkpoint-every", a.checkpoint_every, "Seconds between checkpoints (with --workers: the buffer's snapshots; the learner's, at most 60)")->check(positive())->capture_default_str();
  t.progress_every = c->add_option("--progress-every", a.progress_every, "Seconds between progress lines")->check(positive())->capture_default_str();
  t.domain = c->add_option("--domain", a.domain, "With --workers: DDS domain id of the plane")->check(in_range(0, 232))->capture_default_str();
  t.discovery_server = c->add_option("--discovery-server", a.discovery_server, "With --workers: IP:PORT of a Fast DDS discovery server")->check(bus::ipv4_port());
  t.security = c->add_option("--security", a.security_dir,
                             "With --workers: DDS-Security folder (rdip security init); the services join as its roles "
                             "buffer, learner, worker and monitor (docs/security.md)")
                   ->transform([](std::string p) { return std::filesystem::absolute(p).string(); }, "", "absolute path");
  t.plane = {t.domain, t.discovery_server, t.security,
             c->add_option("--publish-every", a.publish_every, "With --workers: learner updates per policy version")->check(finite_at_least(1))};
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
  c.env.seed = a.seed;
  c.env.ep_encoding = a.ep_encoding == "onehot" ? policy::EpEncoding::kOneHot : policy::EpEncoding::kScalar;
  c.env.reward = a.reward == "printed" ? env::RewardForm::kPrinted : env::RewardForm::kCorrected;
  c.env.rate_scale = a.rate_scale;
  c.env.limits.max_arm_speed = a.max_arm_speed;
  c.env.start.at_equilibrium = a.start_at_equilibrium;
  c.env.start.at_target = a.start_at_target;
  c.env.start.target_angle = a.target_start_angle;
  c.env.start.target_rate = a.target_start_rate;
  c.init_from = a.init_from;
  c.demos = a.demos;
  c.demo_fraction = a.demo_fraction;
  c.lqr_catch = a.lqr_catch;
  c.catch_options = a.catching;
  c.catch_targets = a.catch_targets;
  c.env.fixed_target = a.fixed_target;
  // The deployed path as rdip evaluate, demos and finetune spell and check it.
  DeployedPathArgs path;
  path.encoders = a.encoders, path.rates = a.rates, path.latency_ms = a.latency_ms;
  if (Status s = apply_deployed_path(path, c.env); !s) return Error{s.message()};
  c.env.param_spread = a.param_spread;
  c.env.episode_steps = a.episode_steps;
  auto params = model::params_from_options(a.params_path, a.sets, c.env.params);
  if (!params) return Error{params.message()};
  c.env.params = *params;
  c.tqc.seed = a.seed;
  c.tqc.batch_size = a.batch;
  c.tqc.actor_hidden = a.actor_hidden;
  c.tqc.critic_hidden = a.critic_hidden;
  c.tqc.n_critics = a.critics;
  c.tqc.n_quantiles = a.quantiles;
  c.tqc.quantiles_to_drop = a.drop;
  c.tqc.actor_lr = c.tqc.critic_lr = c.tqc.alpha_lr = a.lr;
  if (a.actor_lr != 0) c.tqc.actor_lr = a.actor_lr;
  c.tqc.learn_alpha = !a.fixed_alpha;
  c.tqc.gamma = a.gamma;
  c.tqc.tau = a.tau;
  c.tqc.bc_weight = a.bc_weight;
  c.tqc.initial_alpha = a.initial_alpha;
  c.init_log_std = a.init_log_std;
  c.actor_freeze = a.actor_freeze;
  // A checkpoint brings its own spread and alpha: these would do nothing.
  const bool from_checkpoint = !a.init_from.empty() && std::filesystem::path(a.init_from).extension() != ".rdpol";
  if (from_checkpoint && a.init_log_std != trainer::TrainConfig{}.init_log_std)
    return Error{"--init-log-std is for --init-from POLICY.rdpol (a checkpoint brings the actor's own)"};
  if (from_checkpoint && a.initial_alpha != tqc::TqcOptions{}.initial_alpha)
    return Error{"--initial-alpha does nothing with --init-from a checkpoint (it brings its own alpha)"};
  if (a.fixed_alpha && a.target_entropy != "auto")
    return Error{"--target-entropy does nothing with --fixed-alpha (alpha is not tuned)"};
  if (a.target_entropy != "auto") {
    char* end = nullptr;
    const float h = std::strtof(a.target_entropy.c_str(), &end);
    if (end == a.target_entropy.c_str() || *end != '\0' || !std::isfinite(h))
      return Error{"--target-entropy must be a number or auto, got '" + a.target_entropy + "'"};
    c.tqc.target_entropy_auto = false;
    c.tqc.target_entropy = h;
  }
  return c;
}

// Reads the saved command line of a run and parses it as given then.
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
  if (a.encoders && a.rates.empty()) a.rates = env::rate_estimate_name(env::RateEstimate::kDifference);
  return a;
}

// The run's command line for --resume; through the encoders with the rate estimate named even
// when it was the default (so that a later default does not change a resumed run).
Status save_args(const std::string& run_dir, const std::vector<std::string>& argv, const TrainArgs& a) {
  std::error_code ec;
  std::filesystem::create_directories(run_dir, ec);
  std::string text;
  for (const auto& s : argv)
    if (s != "--resume") text += s + "\n";
  if (a.encoders && a.rates.empty()) text += std::string("--rates\n") + env::rate_estimate_name(env::rig_encoders().rates) + "\n";
  const Status s = write_text_atomically((std::filesystem::path(run_dir) / kArgsFile).string(), text);
  return s ? Status::Ok() : Status(Error{"cannot write " + std::string(kArgsFile) + " in '" + run_dir + "': " + s.message()});
}

using TrainerSignals = StopOnSignal<trainer::LocalTrainer>;

PlaneLaunch to_launch(const TrainArgs& a) {
  PlaneLaunch l;
  l.workers = a.workers, l.resume = a.resume, l.run_dir = a.run_dir, l.domain = a.domain;
  l.discovery_server = a.discovery_server, l.security_dir = a.security_dir, l.steps = a.steps, l.envs = a.envs, l.seed = a.seed;
  l.learning_starts = a.learning_starts, l.updates_per_step = a.updates_per_step, l.buffer = a.buffer;
  l.prioritized = a.prioritized, l.per_alpha = a.per_alpha, l.per_beta = a.per_beta;
  l.per_beta_updates = a.per_beta_updates, l.per_eps = a.per_eps;
  l.batch = a.batch, l.actor_hidden = a.actor_hidden, l.critic_hidden = a.critic_hidden;
  l.critics = a.critics, l.quantiles = a.quantiles, l.drop = a.drop, l.lr = a.lr, l.gamma = a.gamma, l.tau = a.tau;
  l.ep_encoding = a.ep_encoding, l.reward = a.reward, l.rate_scale = a.rate_scale;
  l.max_arm_speed = a.max_arm_speed, l.start_at_equilibrium = a.start_at_equilibrium, l.episode_steps = a.episode_steps, l.params_path = a.params_path;
  l.start_at_target = a.start_at_target, l.target_start_angle = a.target_start_angle;
  l.target_start_rate = a.target_start_rate;
  l.encoders = a.encoders, l.rates = a.rates, l.latency_ms = a.latency_ms, l.param_spread = a.param_spread;
  l.sets = a.sets, l.checkpoint_every = a.checkpoint_every, l.progress_every = a.progress_every;
  l.publish_every = a.publish_every;
  l.lqr_catch = a.lqr_catch, l.catching = a.catching, l.catch_targets = a.catch_targets;
  return l;
}

// One option against another, named both (each alone is checked as it is parsed); empty when none.
std::string cross_option_problem(const TrainArgs& a) {
  for (const auto& [name, layers] : {std::pair{"--actor-hidden", a.actor_hidden.size()}, {"--critic-hidden", a.critic_hidden.size()}})
    if (layers > static_cast<std::size_t>(tqc::TqcOptions::kMaxHiddenLayers))
      return std::string(name) + ": at most " + std::to_string(tqc::TqcOptions::kMaxHiddenLayers) + " layers, got " +
             std::to_string(layers);
  if (std::string p = drop_problem(a.drop, a.quantiles); !p.empty()) return p;
  if (a.buffer < a.batch)
    return "--buffer (" + std::to_string(a.buffer) + ") must be at least --batch (" + std::to_string(a.batch) + ")";
  if (std::string p = start_shares_problem(a.start_at_equilibrium, a.start_at_target); !p.empty()) return p;
  // The freeze counts the agent's updates from 0: a policy file's fresh agent, not a checkpoint's.
  if (a.actor_freeze > 0 && std::filesystem::path(a.init_from).extension() != ".rdpol")
    return "--actor-freeze takes effect only with --init-from POLICY.rdpol";
  if (!a.demos.empty() && a.prioritized) return "--demos are mixed into uniform replay only, not with --prioritized";
  return "";
}

int run_train(TrainArgs args, const TrainOptions& given, const std::vector<std::string>& argv) {
  if (args.workers < 0) {
    report_error(kWho, "--workers must be >= 1, got " + std::to_string(args.workers));
    return kBadInput;
  }
  if (!args.resume && args.local == (args.workers > 0)) {
    report_error(kWho, "give --local (one process) or --workers N (the DDS training plane), one of the two");
    return kBadInput;
  }
  if (!args.resume && !args.prioritized)
    for (const CLI::Option* o : given.per)
      if (o->count() > 0) {
        report_error(kWho, o->get_name() + " takes effect only with --prioritized");
        return kBadInput;
      }
  if (!args.resume && !args.lqr_catch)
    for (const CLI::Option* o : given.catching)
      if (o->count() > 0) {
        report_error(kWho, o->get_name() + " takes effect only with --lqr-catch");
        return kBadInput;
      }
  if (!args.resume && args.start_at_target == 0)
    for (const CLI::Option* o : given.near_target)
      if (o->count() > 0) {
        report_error(kWho, o->get_name() + " takes effect only with --start-at-target");
        return kBadInput;
      }
  if (!args.resume && args.init_from.empty() && given.init_log_std->count() > 0) {
    report_error(kWho, "--init-log-std takes effect only with --init-from POLICY.rdpol");
    return kBadInput;
  }
  if (!args.resume && args.local)
    for (const CLI::Option* o : given.plane)
      if (o->count() > 0) {
        report_error(kWho, o->get_name() + " takes effect only with --workers (the training plane)");
        return kBadInput;
      }
  if (!args.resume && args.demos.empty())
    for (const CLI::Option* o : {given.demo_fraction, given.bc_weight})
      if (o->count() > 0) {
        report_error(kWho, o->get_name() + " takes effect only with --demos");
        return kBadInput;
      }
  if (args.resume) {
    for (const CLI::Option* o : given.run_shaping)
      if (o->count() > 0) {
        report_error(kWho, "--resume takes the run's saved options; only --steps, --checkpoint-every and "
                           "--progress-every may be given (got " + o->get_name() + ")");
        return kBadInput;
      }
    auto saved = saved_args(args.run_dir);
    if (!saved) {
      report_error(kWho, saved.message());
      return kBadInput;
    }
    const TrainArgs now = args;
    // A local run resumes locally and a plane run on the plane, with as many workers as given.
    const auto mode = [](const TrainArgs& x) { return x.local ? "--local" : "--workers N"; };
    if ((now.local || now.workers > 0) && now.local != saved->local) {
      report_error(kWho, "--resume: the run in '" + now.run_dir + "' trains with " + mode(*saved) + ", not " + mode(now));
      return kBadInput;
    }
    args = *saved;
    args.resume = true;
    args.run_dir = now.run_dir;  // where it is now (the saved one may be relative to another directory)
    if (now.workers > 0) args.workers = now.workers;
    if (given.steps->count() > 0) args.steps = now.steps;
    if (given.checkpoint_every->count() > 0) args.checkpoint_every = now.checkpoint_every;
    if (given.progress_every->count() > 0) args.progress_every = now.progress_every;
    for (const CLI::Option* o : {given.domain, given.discovery_server, given.security})
      if (args.local && o->count() > 0) {
        report_error(kWho, o->get_name() + " takes effect only with --workers (the run in '" + now.run_dir + "' is local)");
        return kBadInput;
      }
    if (given.domain->count() > 0) args.domain = now.domain;
    if (given.discovery_server->count() > 0) args.discovery_server = now.discovery_server;
    if (given.security->count() > 0) args.security_dir = now.security_dir;
  }
  if (args.workers > 0 && !args.local) {  // before the checks of those options against others
    const char* local_only = !args.init_from.empty()       ? "--init-from"
                             : args.actor_freeze > 0           ? "--actor-freeze"
                             : args.initial_alpha != tqc::TqcOptions{}.initial_alpha ? "--initial-alpha"
                             : !args.demos.empty()             ? "--demos"
                             : args.fixed_target != -1         ? "--fixed-target"
                             : args.target_entropy != "auto"   ? "--target-entropy"
                             : args.actor_lr != 0              ? "--actor-lr"
                             : args.fixed_alpha                ? "--fixed-alpha"
                                                               : nullptr;
    if (local_only) {
      report_error(kWho, std::string(local_only) + " is available with --local only");
      return kBadInput;
    }
  }
  if (const std::string p = cross_option_problem(args); !p.empty()) {
    report_error(kWho, p);
    return kBadInput;
  }
  auto config = to_config(args);
  if (!config) {
    report_error(kWho, config.message());
    return kBadInput;
  }
  if (args.workers > 0 && !args.local) {
    // The same options as --local, checked the same way before anything starts.
    trainer::TrainConfig check = *config;
    if (auto problems = check.validate(); !problems.empty()) {
      report_error(kWho, "training config: " + join_problems(problems));
      return kBadInput;
    }
    return run_plane(to_launch(args), [&] {
      if (args.resume) return true;
      const Status s = save_args(args.run_dir, argv, args);
      if (!s) report_error(kWho, s.message());
      return s.ok();
    });
  }
  auto trainer = trainer::LocalTrainer::create(*config, args.resume);
  if (!trainer) {
    report_error(kWho, trainer.message());
    return kBadInput;
  }
  if (!args.resume) {
    if (auto s = save_args(args.run_dir, argv, args); !s) {
      report_error(kWho, s.message());
      return kOutputFailed;
    }
  }
  TrainerSignals::install();
  TrainerSignals::attach(&*trainer);
  auto summary = trainer->run([](const trainer::ProgressRow& row) { std::printf("%s\n", row.line().c_str()); std::fflush(stdout); });
  TrainerSignals::detach();
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  if (!summary) {
    report_error(kWho, "training failed: " + summary.message());
    return kSimulationFailed;
  }
  const std::string mean = std::isfinite(summary->mean_return) ? "mean return " + format_number(summary->mean_return, 4)
                                                                : std::string("no episode finished");
  std::printf("%s after %lld steps, %lld updates, %.0f s; %s; policy %s/policy.rdpol\n",
              summary->stopped_early ? "stopped" : "done", static_cast<long long>(summary->steps),
              static_cast<long long>(summary->updates), summary->wall_s, mean.c_str(), args.run_dir.c_str());
  if (summary->stopped_early)
    std::printf("continue with: rdip train --local --resume --run-dir %s\n", args.run_dir.c_str());
  return kOk;
}

}  // namespace

void add_train_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<TrainArgs>();
  CLI::App* train = app.add_subcommand("train", "Train a TQC policy for the twelve transitions");
  train->footer(
      "Ctrl-C or SIGTERM checkpoints and stops; --resume continues. Exit status: 0 done or stopped; "
      "2 bad input (one line on stderr); 1 the run directory could not be written; 3 training failed.");
  const TrainOptions given = add_options(train, *args);
  train->callback([args, given, train, &exit_code] {
    // The arguments as given, for --resume to replay.
    std::vector<std::string> argv;
    for (const CLI::Option* o : train->get_options()) {
      if (o->count() == 0 || o->get_name() == "--help") continue;
      if (o->get_expected_min() == 0) {
        argv.push_back(o->get_name());
        continue;
      }
      for (const auto& v : o->results()) argv.push_back(o->get_name()), argv.push_back(v);
    }
    exit_code = run_train(*args, given, argv);
  });
}

}  // namespace rdip::cli
