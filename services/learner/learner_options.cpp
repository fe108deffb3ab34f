#include "learner_options.h"

#include "bus/cli.h"
#include "cli/tqc_options.h"
#include "core/command_line.h"
#include "cli/option_pairs.h"

namespace rdip::learner {

void add_learner_options(CLI::App& app, LearnerArgs& a) {
  LearnerConfig& c = a.config;
  bus::add_bus_options(app, c.bus, "learner");
  app.add_option("--name", c.name, "Name of this learner (its key in credits and metrics)")->capture_default_str()->check(text_length(1, 63));
  app.add_option("--run-dir", c.run_dir, "Run directory: agent.ckpt, learner.state, learner.args, policy.rdpol")->required()->check(text_length(1, 4096));
  app.add_flag("--resume", c.resume, "Continue from the run directory's checkpoint");
  app.add_option("--ep-encoding", a.ep_encoding, "scalar (obs 10) or onehot (obs 13)")->check(CLI::IsMember({"scalar", "onehot"}))->capture_default_str();
  app.add_option("--rate-scale", c.rate_scale, "Observation rate factor (recorded in policy.rdpol)")->capture_default_str()->check(as_float(above(0)));
  app.add_option("--seed", c.tqc.seed, "Agent seed")->capture_default_str()->check(rdip::whole_number());
  const cli::TqcCliOptions tqc = cli::add_tqc_options(app, c.tqc);
  tqc.batch->check(in_range(1, 1024));  // the SampleBatch topic's bound (idl kMaxSampleBatch)
  app.add_option("--publish-every", c.publish_every, "Updates per policy version")->capture_default_str()->check(finite_at_least(1));
  app.add_option("--prefetch", c.prefetch, "Batches requested ahead")->capture_default_str()->check(in_range(1, 32));
  app.add_option("--checkpoint-every", c.checkpoint_every_s, "Seconds between checkpoints")->capture_default_str()->check(positive());
  app.add_option("--metrics-every", c.metrics_every_s, "Seconds between metrics")->capture_default_str()->check(positive());
  app.add_option("--total-steps", c.total_steps, "Stop once the buffer has inserted this many transitions (0: never)")->capture_default_str()->check(whole_number());
  app.add_option("--candidate-every", c.candidate_every,
                 "Also write the policy as RUN_DIR/candidates/candidate-N.rdpol at every N transitions inserted (0: never)")
      ->capture_default_str()->check(whole_number());
  app.add_option("--max-updates", c.max_updates, "Stop after this many updates (0: never)")->capture_default_str()->check(whole_number());
  app.add_option("--update-threads", c.update_threads, "Threads of each TQC update, the critics side by side (the same result on any count)")
      ->capture_default_str()->check(in_range(1, 64));
}

std::string finish_learner_config(const CLI::App& app, LearnerArgs& a) {
  LearnerConfig& c = a.config;
  if (const std::string p = cli::drop_problem(c.tqc.quantiles_to_drop, c.tqc.n_quantiles); !p.empty()) return p;
  // What shapes the run (learner.args): every option but those that may change on a resume.
  c.run_options = run_options_of(app, {"--run-dir", "--resume", "--name", "--domain", "--qos-file", "--participant-profile",
                                       "--discovery-server", "--peers", "--security", "--identity", "--publish-every", "--prefetch",
                                       "--checkpoint-every",
                                       "--metrics-every", "--total-steps", "--max-updates", "--candidate-every", "--update-threads"});
  for (RunOption& o : c.run_options)  // float options in a float's one spelling
    if (o.name == "--lr" || o.name == "--actor-lr" || o.name == "--gamma" || o.name == "--tau" || o.name == "--rate-scale" ||
        o.name == "--initial-alpha" || o.name == "--target-entropy")
      o.value = canonical_float_value(o.value);
  c.ep_one_hot = a.ep_encoding == "onehot";
  c.tqc.obs_size = c.ep_one_hot ? 13 : 10;
  c.tqc.act_size = 1;
  return "";
}

}  // namespace rdip::learner
