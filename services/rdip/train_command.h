// `rdip train`: training. `--local` runs everything in this process (libs/trainer); the
// distributed plane over DDS (`--workers N`) is issue 4.
#pragma once

#include <CLI/CLI.hpp>

namespace rdip::cli {

void add_train_command(CLI::App& app, int& exit_code);

}  // namespace rdip::cli
