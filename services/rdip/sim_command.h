// `rdip sim`: open-loop simulation of Eq. (6) from a given state under a held input, written as
// CSV. The options, their defaults and the exit statuses are in the command's --help and in
// sim_command.cpp.
#pragma once

namespace CLI {
class App;
}

namespace rdip::cli {

// Adds the `sim` subcommand to `app`. When the command line selects it, the simulation runs
// after a successful parse (from inside app.parse()) and its ExitCode (cli.h) is stored in
// `exit_code`, which must outlive the parse.
void add_sim_command(CLI::App& app, int& exit_code);

}  // namespace rdip::cli
