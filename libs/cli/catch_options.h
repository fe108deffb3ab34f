// The deployed controller's catch-region options on a command line, one spelling for every
// binary that runs or evaluates it (controller, rdip evaluate, rdip train --lqr-catch).
#pragma once

#include <CLI/CLI.hpp>
#include <map>
#include <string>
#include <cctype>
#include <vector>

#include "control/policy_controller.h"
#include "core/command_line.h"

namespace rdip::cli {

// --catch-rule box|level, --catch-angle, --catch-rate (box), --catch-level (level); `prefix`
// starts each description ("policy mode: ", "With --lqr-catch: "). Returns the options added.
// Each value is checked as it is parsed, to the bounds of PolicyControllerOptions::validate(), so
// that a bad one is refused naming its flag.
inline std::vector<CLI::Option*> add_catch_options(CLI::App& app, control::PolicyControllerOptions& o,
                                                   const std::string& prefix) {
  const std::map<std::string, control::CatchRule> rules{{"box", control::CatchRule::kBox},
                                                        {"level", control::CatchRule::kLevel}};
  std::vector<CLI::Option*> added;
  // A transform runs before those added earlier: the check of the name first, then the map to the
  // enum. The map writes the enum's number back into the option's results, so a saved command
  // line (rdip train's train_args.txt) holds 0 or 1: those are accepted too.
  const CLI::Validator box_or_level(
      [](std::string& s) -> std::string {
        std::string lower = s;
        for (char& ch : lower) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
        if (lower == "box" || lower == "level" || lower == "0" || lower == "1") return "";
        return "must be box or level, got " + s;
      },
      "");
  added.push_back(app.add_option("--catch-rule", o.rule,
                 prefix + "the catch region: box (pendulum angles and rates) or level (the LQR's Lyapunov level); "
                 "default " + std::string(o.rule == control::CatchRule::kLevel ? "level" : "box"))
      ->transform(CLI::CheckedTransformer(rules, CLI::ignore_case))
      ->transform(box_or_level));
  // (0, pi], pi rounded up to 3.15 as the library has it.
  added.push_back(app.add_option("--catch-angle", o.catch_angle, prefix + "box: the pendulums' angle errors below this [rad]")
                      ->capture_default_str()
                      ->check(interval(0, 3.15, "(]")));
  added.push_back(app.add_option("--catch-rate", o.catch_rate, prefix + "box: the pendulum rates below this [rad/s]")
                      ->capture_default_str()
                      ->check(interval(0, 1e3, "()")));
  added.push_back(app.add_option("--catch-level", o.catch_level,
                                 prefix + "level: e'Pe / c* below this (1: the largest unsaturated Lyapunov ellipsoid)")
                      ->capture_default_str()
                      ->check(interval(0, 1e6, "()")));
  return added;
}

}  // namespace rdip::cli
