// Plots for the subcommands' reports: gnuplot runs a script the subcommand wrote. A missing or
// failing gnuplot is a warning (the report's data files are still written), never an error.
#pragma once

#include <string>

namespace rdip::cli {

// Runs `gnuplot SCRIPT`, which draws `output`; an earlier `output` is removed first, so that a
// plot that fails leaves none (not the last run's). On failure prints "WHO: warning: gnuplot
// failed; no OUTPUT" and returns false.
bool run_gnuplot(const std::string& script, const std::string& who, const std::string& output);

}  // namespace rdip::cli
