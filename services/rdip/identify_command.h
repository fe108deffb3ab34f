// `rdip identify RECORDING...`: system identification (paper §2.2, libs/sysid): per-pendulum
// least squares (Eqs. 7-12), then the bounded trajectory fit (Ceres) of Table 1's parameters,
// an identifiability report, and the parameter YAML every other tool reads.
#pragma once

#include <CLI/CLI.hpp>

namespace rdip::cli {

void add_identify_command(CLI::App& app, int& exit_code);

}  // namespace rdip::cli
