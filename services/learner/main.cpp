// learner: the training plane's TQC learner (learner.h). The TQC options have the names of
// `rdip train`'s. Every option can also come from a TOML/INI file (--config).
// Exit status (docs/services.md): 0 stopped or done (checkpoint written); 2 a config error (one
// line, before anything starts); 3 a failure while running (a refused sample request among them).
#include <CLI/CLI.hpp>

#include <cstdio>

#include "core/command_line.h"
#include "bus/cli.h"
#include "core/service_main.h"
#include "learner.h"
#include "shared/option_pairs.h"

int main(int argc, char** argv) {
  using namespace rdip;
  learner::LearnerConfig c;
  std::string ep_encoding = "scalar";
  float lr = c.tqc.actor_lr;
  CLI::App app{"rdip learner: TQC fed by the replay buffer, publishing policy versions", "learner"};
  app.set_config("--config", "", "TOML/INI file with any of these options");
  bus::add_bus_options(app, c.bus, "learner");
  app.add_option("--name", c.name, "Name of this learner (its key in credits and metrics)")->capture_default_str()->check(text_length(1, 63));
  app.add_option("--run-dir", c.run_dir, "Run directory: agent.ckpt, learner.state, learner.args, policy.rdpol")->required()->check(text_length(1, 4096));
  app.add_flag("--resume", c.resume, "Continue from the run directory's checkpoint");
  app.add_option("--ep-encoding", ep_encoding, "scalar (obs 10) or onehot (obs 13)")->check(CLI::IsMember({"scalar", "onehot"}))->capture_default_str();
  app.add_option("--rate-scale", c.rate_scale, "Observation rate factor (recorded in policy.rdpol)")->capture_default_str()->check(as_float(above(0)));
  app.add_option("--seed", c.tqc.seed, "Agent seed")
      ->capture_default_str()
      ->check(rdip::whole_number());
  app.add_option("--batch", c.tqc.batch_size, "Minibatch size")->capture_default_str()->check(in_range(1, 1024));  // idl kMaxSampleBatch
  app.add_option("--actor-hidden", c.tqc.actor_hidden, "Actor hidden layer sizes")->delimiter(',')->capture_default_str()->check(finite_at_least(1));
  app.add_option("--critic-hidden", c.tqc.critic_hidden, "Critic hidden layer sizes")->delimiter(',')->capture_default_str()->check(finite_at_least(1));
  app.add_option("--critics", c.tqc.n_critics, "Number of critics N")->capture_default_str()->check(finite_at_least(1));
  app.add_option("--quantiles", c.tqc.n_quantiles, "Quantiles per critic M")->capture_default_str()->check(finite_at_least(1));
  app.add_option("--drop", c.tqc.quantiles_to_drop, "Top quantiles dropped per critic d (less than --quantiles)")->capture_default_str()->check(finite_at_least(0));
  app.add_option("--lr", lr, "Learning rate of actor, critics and entropy coefficient")->capture_default_str()->check(as_float(above(0)));
  app.add_option("--gamma", c.tqc.gamma, "Discount")->capture_default_str()->check(as_float(interval(0, 1, "()")));
  app.add_option("--tau", c.tqc.tau, "Polyak factor")->capture_default_str()->check(as_float(interval(0, 1, "(]")));
  app.add_option("--publish-every", c.publish_every, "Updates per policy version")->capture_default_str()->check(finite_at_least(1));
  app.add_option("--prefetch", c.prefetch, "Batches requested ahead")->capture_default_str()->check(in_range(1, 32));
  app.add_option("--checkpoint-every", c.checkpoint_every_s, "Seconds between checkpoints")->capture_default_str()->check(positive());
  app.add_option("--metrics-every", c.metrics_every_s, "Seconds between metrics")->capture_default_str()->check(positive());
  app.add_option("--total-steps", c.total_steps, "Stop once the buffer has inserted this many transitions (0: never)")->capture_default_str()->check(whole_number());
  app.add_option("--candidate-every", c.candidate_every,
                 "Also write the policy as RUN_DIR/candidates/candidate-N.rdpol at every N transitions inserted (0: never)")
      ->capture_default_str()->check(whole_number());
  app.add_option("--max-updates", c.max_updates, "Stop after this many updates (0: never)")->capture_default_str()->check(whole_number());
  if (auto exit_status = rdip::parse_command_line(app, argc, argv, "learner")) return *exit_status;
  if (const std::string p = cli::drop_problem(c.tqc.quantiles_to_drop, c.tqc.n_quantiles); !p.empty()) {
    std::fprintf(stderr, "learner: %s\n", p.c_str());
    return 2;
  }
  // What shapes the run (learner.args): every option but those that may change on a resume.
  c.run_options = run_options_of(app, {"--run-dir", "--resume", "--name", "--domain", "--qos-file", "--participant-profile",
                                       "--discovery-server", "--security", "--identity", "--publish-every", "--prefetch", "--checkpoint-every",
                                       "--metrics-every", "--total-steps", "--max-updates", "--candidate-every"});
  for (RunOption& o : c.run_options)  // float options in a float's one spelling
    if (o.name == "--lr" || o.name == "--gamma" || o.name == "--tau" || o.name == "--rate-scale")
      o.value = canonical_float_value(o.value);
  c.ep_one_hot = ep_encoding == "onehot";
  c.tqc.obs_size = c.ep_one_hot ? 13 : 10;
  c.tqc.act_size = 1;
  c.tqc.actor_lr = c.tqc.critic_lr = c.tqc.alpha_lr = lr;
  if (auto p = c.validate(); !p.empty()) {
    std::fprintf(stderr, "learner: config: %s\n", join_problems(p).c_str());
    return 2;
  }
  if (rdip::Status st = c.bus.check_security(); !st) {  // before anything is written or joined
    std::fprintf(stderr, "learner: %s\n", st.message().c_str());
    return 2;
  }
  // On the training plane create()'s errors exit 2 (docs/services.md, "Exit codes"): the launcher
  // does not restart a learner that refuses its configuration or checkpoint.
  return service::create_run_report<learner::Learner>(
      "learner", [&] { return learner::Learner::create(c); },
      [](const learner::LearnerSummary& s) {
        std::printf("learner: %s: %lld updates, policy version %u, buffer inserted %llu\n", s.done ? "done" : "stopped",
                    static_cast<long long>(s.updates), s.policy_version, static_cast<unsigned long long>(s.inserted));
        return service::kDone;
      },
      service::kBadInput);
}
