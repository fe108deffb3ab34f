// `rdip evaluate POLICY`: the transition matrix, mean reward and recovery of an exported policy
// (libs/eval), as a JSON report and a PNG heat map.
#pragma once

#include <CLI/CLI.hpp>

namespace rdip::cli {

void add_evaluate_command(CLI::App& app, int& exit_code);

}  // namespace rdip::cli
