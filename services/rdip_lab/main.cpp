// `rdip-lab`: the research bench, apart from the user's `rdip` (docs/research_tools.md): tools
// that exist to find out what works (demonstrations from the MPPI teacher, distillation onto
// labels, fine-tuning by ES, exact gradients or SHAC), with the scripts that chain them
// (scripts/distill_*.sh, scripts/finetune_*.sh). `rdip make-policy` runs the stages that proved
// themselves through libs/recipe, not through these commands. Same conventions as rdip: each
// subcommand runs from inside the parse; parse errors are one line and exit status 2 (cli/cli.h).
#include <CLI/CLI.hpp>

#include <string>

#include "cli/cli.h"
#include "core/version.h"
#include "demos_command.h"
#include "distill_command.h"
#include "finetune_command.h"

int main(int argc, char** argv) {
  CLI::App app{"Rotary double-inverted pendulum: the research bench (demonstrations, distillation, fine-tuning).",
               "rdip-lab"};
  app.set_version_flag("--version", std::string("rdip-lab ") + rdip::kVersion);
  int exit_code = rdip::cli::kOk;
  rdip::cli::add_demos_command(app, exit_code);
  rdip::cli::add_distill_command(app, exit_code);
  rdip::cli::add_finetune_command(app, exit_code);
  return rdip::cli::run_subcommands(app, argc, argv, exit_code);
}
