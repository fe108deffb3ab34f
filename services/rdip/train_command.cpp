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
#include "cli/cli.h"
#include "core/binary_io.h"
#include "core/stop_signal.h"
#include "cli/deployed_path.h"
#include "model/params.h"
#include "plane_launcher.h"
#include "cli/catch_options.h"
#include "cli/option_pairs.h"
#include "train_args.h"
#include "trainer/local_trainer.h"

namespace rdip::cli {

namespace {

using namespace train;

constexpr const char* kWho = "rdip train";

using TrainerSignals = StopOnSignal<trainer::LocalTrainer>;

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
  if (!args.resume && args.env.start_at_target == 0)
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
        report_error(kWho, "--resume takes the run's saved options; only --steps, --checkpoint-every, "
                           "--progress-every and --update-threads may be given (got " + o->get_name() + ")");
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
    if (given.update_threads->count() > 0) args.update_threads = now.update_threads;
    for (const CLI::Option* o : given.bus)
      if (args.local && o->count() > 0) {
        report_error(kWho, o->get_name() + " takes effect only with --workers (the run in '" + now.run_dir + "' is local)");
        return kBadInput;
      }
    bus::take_given(given.bus, now.bus, args.bus);  // the plane's transport may change
  }
  if (args.workers > 0 && !args.local) {  // before the checks of those options against others
    // What the plane cannot do yet, and why (every other option works on both paths: the TQC
    // options reach the learner as cli/tqc_options.h spells them).
    struct LocalOnly {
      bool given;
      const char* name;
      const char* why;
    };
    const LocalOnly local_only[] = {
        {!args.init_from.empty(), "--init-from", "the plane's learner starts from a fresh agent (it loads no other run or policy)"},
        {args.actor_freeze > 0, "--actor-freeze", "it goes with --init-from, and the plane's learner starts from a fresh agent"},
        {!args.demos.empty(), "--demos", "the plane's replay buffer holds only the workers' transitions (the local trainer mixes demonstrations in)"},
    };
    for (const LocalOnly& o : local_only)
      if (o.given) {
        report_error(kWho, std::string(o.name) + " is available with --local only: " + o.why);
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
