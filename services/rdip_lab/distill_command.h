// `rdip-lab distill POLICY --demos FILE[,FILE] --out NEW`: the policy fitted to the labels of
// demonstrations files (libs/tqc/distill.h); with `rdip-lab demos --label-only` labels on the
// policy's own states, one DAgger iteration.
#pragma once

#include <CLI/CLI.hpp>

namespace rdip::cli {

void add_distill_command(CLI::App& app, int& exit_code);

}  // namespace rdip::cli
