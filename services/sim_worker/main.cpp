// sim_worker: one simulation worker of the training plane (sim_worker.h). The environment
// options are `rdip train`'s (cli/env_options.h, declared once). Every option can also come from
// a TOML/INI file (--config). Exit status (docs/services.md): 0 stopped; 2 a config error (one line, before
// anything starts); 3 a failure while running.
#include <CLI/CLI.hpp>

#include <cstdio>

#include "bus/cli.h"
#include "cli/env_options.h"
#include "core/command_line.h"
#include "core/service_main.h"
#include "model/params.h"
#include "cli/catch_options.h"
#include "sim_worker.h"

int main(int argc, char** argv) {
  using namespace rdip;
  sim_worker::WorkerConfig c;
  cli::EnvArgs env;
  std::string catch_params_path;
  CLI::App app{"rdip simulation worker: batched environments acting with the latest policy", "sim_worker"};
  app.set_config("--config", "", "TOML/INI file with any of these options");
  bus::add_bus_options(app, c.bus, "worker");
  app.add_option("--index", c.index, "Worker index k (name sim_worker/k, seeds)")->capture_default_str()->check(rdip::in_range(0, 9999));
  app.add_option("--envs", c.num_envs, "Environments stepped together")->capture_default_str()->check(rdip::in_range(1, 4096));
  app.add_option("--seed", c.env.seed, "Run seed (instance i of worker k uses seed + k * envs + i)")
      ->capture_default_str()
      ->check(rdip::whole_number());
  app.add_option("--actor-hidden", c.actor_hidden, "Actor hidden layer sizes (as the learner's)")->delimiter(',')->capture_default_str()->check(rdip::finite_at_least(1));
  cli::add_env_options(app, env);
  app.add_option("--publish-batch", c.publish_batch, "Transitions per TransitionBatch")->capture_default_str()->check(rdip::in_range(1, 512));  // idl kMaxTransitionsPerBatch
  app.add_option("--cvode-fraction", c.cvode_fraction, "Fraction of episodes checked against CVODE")->capture_default_str()->check(rdip::in_range(0, 1));
  app.add_option("--cvode-seconds", c.cvode_seconds, "Seconds of each checked episode")->capture_default_str()->check(rdip::interval(0, 3600, "(]"));
  app.add_option("--stats-every", c.stats_every_s, "Seconds between statistics")->capture_default_str()->check(rdip::positive());
  app.add_flag("--lqr-catch", c.lqr_catch,
                                        "Train the deployed controller: the LQR acts wherever it would catch (as rdip train --local --lqr-catch)");
  std::vector<CLI::Option*> catching = cli::add_catch_options(app, c.catch_options, "With --lqr-catch: ");
  catching.push_back(app.add_option("--catch-targets", c.catch_targets, "With --lqr-catch: the target EPs the catch acts for")
                         ->delimiter(',')->check(rdip::in_range(0, 3))->capture_default_str());
  catching.push_back(app.add_option("--catch-params", catch_params_path,
                                    "With --lqr-catch: the parameter YAML the catch's LQR is designed on (the controller's "
                                    "--params; default Table 2)"));
  app.add_option("--max-steps", c.max_steps, "Stop after this many transitions (0: until stopped; with --state, over the worker's restarts)")->capture_default_str()->check(rdip::whole_number());
  app.add_option("--state", c.state_path, "File keeping the steps and episodes counted: resumed from at start, so a restarted worker's counts never go back");
  app.add_option("--ack-wait", c.ack_wait_s, "Seconds to wait on stopping for the buffer to acknowledge the last batches")->capture_default_str()->check(rdip::in_range(0, 3600));
  if (auto exit_status = rdip::parse_command_line(app, argc, argv, "sim_worker")) return *exit_status;
  if (!c.lqr_catch)
    for (const CLI::Option* o : catching)
      if (o->count() > 0) {
        std::fprintf(stderr, "sim_worker: %s takes effect only with --lqr-catch\n", o->get_name().c_str());
        return 2;
      }
  if (rdip::Status st = cli::apply_env(env, c.env); !st) {
    std::fprintf(stderr, "sim_worker: %s\n", st.message().c_str());
    return 2;
  }
  // With latency the input changes inside an agent step and no episode is checked (sim_worker.cpp).
  if (env.latency_ms > 0 && c.cvode_fraction > 0 && app.get_option("--cvode-fraction")->count() > 0) {
    std::fprintf(stderr, "sim_worker: --cvode-fraction takes effect only without --latency-ms\n");
    return 2;
  }
  if (!catch_params_path.empty()) {
    auto m = model::load_params_yaml(catch_params_path);
    if (!m) {
      std::fprintf(stderr, "sim_worker: --catch-params: %s\n", m.message().c_str());
      return 2;
    }
    c.catch_options.lqr_model = *m;
  }
  if (auto p = c.validate(); !p.empty()) {
    std::fprintf(stderr, "sim_worker: config: %s\n", join_problems(p).c_str());
    return 2;
  }
  if (c.lqr_catch) {  // the deployed controller in the loop, in the log
    std::string targets;
    for (int t : c.catch_targets) targets += (targets.empty() ? "EP" : ", EP") + std::to_string(t);
    std::printf("%s: the deployed controller in the loop: the LQR catches (%s %g) toward %s\n", c.name().c_str(),
                c.catch_options.rule == control::CatchRule::kLevel ? "level" : "box",
                c.catch_options.rule == control::CatchRule::kLevel ? c.catch_options.catch_level : c.catch_options.catch_angle,
                targets.c_str());
    std::fflush(stdout);
  }
  if (env.encoders) {  // what the workers observe through, in the log (the bridge's estimate by name)
    std::printf("%s: deployed path: the rig's encoders (rate estimate: %s), latency %d ms\n", c.name().c_str(),
                env::rate_estimate_name(c.env.encoders.rates), env.latency_ms);
    std::fflush(stdout);
  }
  if (rdip::Status st = c.bus.check_security(); !st) {  // before anything is written or joined
    std::fprintf(stderr, "sim_worker: %s\n", st.message().c_str());
    return 2;
  }
  // On the training plane create()'s errors exit 2 (docs/services.md, "Exit codes").
  return service::create_run_report<sim_worker::SimWorker>(
      "sim_worker", [&] { return sim_worker::SimWorker::create(c); },
      [&c](const sim_worker::WorkerSummary& s) {
        std::printf("%s: stopped: %llu steps, %llu episodes, %llu batches, policy version %u\n", c.name().c_str(),
                    static_cast<unsigned long long>(s.steps), static_cast<unsigned long long>(s.episodes),
                    static_cast<unsigned long long>(s.delivery.batches), s.policy_version);
        // What reached the buffer: each batch is kept and sent again until acknowledged (delivery.h).
        const sim_worker::DeliveryCounts& d = s.delivery;
        const char* kept = d.durable ? "acknowledged durable" : "acknowledged (in the buffer's memory: it has no snapshot)";
        if (d.unacked_batches == 0)
          std::printf("%s: sent %llu transitions, all %s (%llu batches sent again, %llu buffer restarts)\n",
                      c.name().c_str(), static_cast<unsigned long long>(d.transitions), kept,
                      static_cast<unsigned long long>(d.resent), static_cast<unsigned long long>(d.buffer_restarts));
        else
          std::printf("%s: sent %llu transitions; %llu of them (%llu batches) were not acknowledged before it stopped: lost\n",
                      c.name().c_str(), static_cast<unsigned long long>(d.transitions),
                      static_cast<unsigned long long>(d.unacked_transitions),
                      static_cast<unsigned long long>(d.unacked_batches));
        return service::kDone;
      },
      service::kBadInput);
}
