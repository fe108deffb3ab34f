// `rdip-lab demos POLICY --out FILE`: demonstrations for `rdip train --local --demos` from the
// deployed controller refined by MPPI (libs/mpc/teacher.h).
#pragma once

#include <CLI/CLI.hpp>

namespace rdip::cli {

void add_demos_command(CLI::App& app, int& exit_code);

}  // namespace rdip::cli
