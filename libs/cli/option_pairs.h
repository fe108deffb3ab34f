// Checks of one command-line option against another that several binaries share, naming both
// flags and their values (each option alone is checked as it is parsed, core/command_line.h).
// Empty when there is no problem.
#pragma once

#include <string>

#include "core/format.h"

namespace rdip::cli {

// --start-at-equilibrium and --start-at-target: shares of one start distribution.
inline std::string start_shares_problem(double at_equilibrium, double at_target) {
  if (at_equilibrium + at_target <= 1) return "";
  return "--start-at-equilibrium (" + format_number(at_equilibrium) + ") + --start-at-target (" +
         format_number(at_target) + ") must be at most 1";
}

// --drop (per critic) leaves at least one of the --quantiles.
inline std::string drop_problem(int drop, int quantiles) {
  if (drop < quantiles) return "";
  return "--drop (" + std::to_string(drop) + ") must be less than --quantiles (" + std::to_string(quantiles) + ")";
}

}  // namespace rdip::cli
