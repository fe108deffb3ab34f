// `rdip monitor`: the training plane's metrics, live (--every), recorded (--csv FILE) or one
// snapshot for scripts (--once).
#pragma once

#include <CLI/CLI.hpp>

namespace rdip::cli {

void add_monitor_command(CLI::App& app, int& exit_code);

}  // namespace rdip::cli
