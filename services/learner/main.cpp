// learner: the training plane's TQC learner (learner.h). The TQC options are `rdip train`'s,
// declared once for both (cli/tqc_options.h; the learner's in learner_options.h). Every option
// can also come from a TOML/INI file (--config).
// Exit status (docs/services.md): 0 stopped or done (checkpoint written); 2 a config error (one
// line, before anything starts); 3 a failure while running (a refused sample request among them).
#include <CLI/CLI.hpp>

#include <cstdio>

#include "core/command_line.h"
#include "core/service_main.h"
#include "learner.h"
#include "learner_options.h"

int main(int argc, char** argv) {
  using namespace rdip;
  learner::LearnerArgs args;
  learner::LearnerConfig& c = args.config;
  CLI::App app{"rdip learner: TQC fed by the replay buffer, publishing policy versions", "learner"};
  app.set_config("--config", "", "TOML/INI file with any of these options");
  learner::add_learner_options(app, args);
  if (auto exit_status = rdip::parse_command_line(app, argc, argv, "learner")) return *exit_status;
  if (const std::string p = learner::finish_learner_config(app, args); !p.empty()) {
    std::fprintf(stderr, "learner: %s\n", p.c_str());
    return 2;
  }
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
