// `rdip validate PARAMS RECORDING`: the open-loop comparison of paper Fig. 3. The recorded arm
// motion drives the model from the recorded initial state; simulated and measured alpha and beta
// go to a PNG (measured solid, simulated dashed) and a CSV, with the error figures on stdout and
// in a JSON report.
#pragma once

#include <CLI/CLI.hpp>

namespace rdip::cli {

void add_validate_command(CLI::App& app, int& exit_code);

}  // namespace rdip::cli
