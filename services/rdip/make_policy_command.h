// `rdip make-policy`: a deployable policy for a rig's parameters, from scratch (issue 28): the
// stages of libs/recipe, their progress on the terminal and in OUT/status.txt (rdip monitor
// --run OUT), the log, the report as rdip evaluate writes it and the curve.
#pragma once

#include <CLI/CLI.hpp>

namespace rdip::cli {

void add_make_policy_command(CLI::App& app, int& exit_code);

}  // namespace rdip::cli
