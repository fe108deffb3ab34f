// `rdip`: the user's and the rig's commands, one subcommand per job. Each subcommand adds itself
// to the CLI11 app (add_*_command) and runs from inside the parse; main only turns parse errors
// into the one-line report and exit status 2 that every subcommand promises (cli/cli.h). The
// research tools (demos, distill, finetune) are `rdip-lab`'s (services/rdip_lab,
// docs/research_tools.md); here they only say so.
#include <CLI/CLI.hpp>

#include <string>

#include "cli/cli.h"
#include "core/version.h"
#include "monitor_command.h"
#include "record_command.h"
#include "security_command.h"
#include "evaluate_command.h"
#include "export_onnx_command.h"
#include "identify_command.h"
#include "make_policy_command.h"
#include "validate_command.h"
#include "sim_command.h"
#include "train_command.h"

namespace {

// A command that moved to `rdip-lab`: hidden from --help, it takes any arguments (its --help
// too) and says where the command is now, in one line, with exit status 2.
void add_moved_command(CLI::App& app, const std::string& name, int& exit_code) {
  CLI::App* c = app.add_subcommand(name, "");
  c->group("");  // hidden from --help
  c->set_help_flag();
  c->allow_extras();
  c->prefix_command();
  c->callback([name, &exit_code] {
    rdip::cli::report_error("rdip " + name, "moved to the research bench: run `rdip-lab " + name +
                                                " ...` (docs/research_tools.md)");
    exit_code = rdip::cli::kBadInput;
  });
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Rotary double-inverted pendulum: simulator and RL training system.", "rdip"};
  app.set_version_flag("--version", std::string("rdip ") + rdip::kVersion);
  int exit_code = rdip::cli::kOk;
  rdip::cli::add_sim_command(app, exit_code);
  rdip::cli::add_train_command(app, exit_code);
  rdip::cli::add_make_policy_command(app, exit_code);
  rdip::cli::add_monitor_command(app, exit_code);
  rdip::cli::add_evaluate_command(app, exit_code);
  rdip::cli::add_identify_command(app, exit_code);
  rdip::cli::add_validate_command(app, exit_code);
  rdip::cli::add_export_onnx_command(app, exit_code);
  rdip::cli::add_record_command(app, exit_code);
  rdip::cli::add_security_command(app, exit_code);
  for (const char* moved : {"demos", "distill", "finetune"}) add_moved_command(app, moved, exit_code);
  return rdip::cli::run_subcommands(app, argc, argv, exit_code);
}
