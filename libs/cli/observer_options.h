// The rate observer's settings on a command line (estimation::ObserverConfig): hardware_bridge's
// own, and those of rdip evaluate|demos|finetune --encoders (deployed_path.h). One spelling and one
// range per option for both (the ranges of ObserverConfig::validate()), and the first of them the
// command line gave, since each takes effect only with the observer.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "core/command_line.h"
#include "estimation/observer.h"

namespace rdip::cli {

struct ObserverFlags {
  std::string given;  // the first observer option on the command line ("--observer-..."); empty: none
};

// `context` begins each help text (e.g. "With --encoders and the observer: ").
inline void add_observer_options(CLI::App& app, estimation::ObserverConfig& c, ObserverFlags& flags,
                                 const std::string& context) {
  constexpr double kMax = estimation::ObserverConfig::kMaxBandwidth;
  const auto add = [&](const char* name, double& value, const std::string& help, const CLI::Validator& range) {
    app.add_option(name, value, context + help)
        ->capture_default_str()
        ->check(range)
        ->each([&flags, name](const std::string&) {
          if (flags.given.empty()) flags.given = name;
        });
  };
  add("--observer-bandwidth", c.bandwidth, "the observer's bandwidth [rad/s]", interval(0, kMax, "(]"));
  add("--observer-rest-bandwidth", c.rest_bandwidth,
      "the observer's bandwidth while its innovations stay within --observer-fast-counts and the arm is at rest "
      "(quiet holds); 0: always --observer-bandwidth [rad/s]",
      interval(0, kMax, "[]"));
  add("--observer-dead-zone", c.dead_zone,
      "the observer's innovation dead zone about the middle of the encoder's count [counts]; 0: none",
      interval(0, 10, "[]"));
  add("--observer-fast-counts", c.fast_counts,
      "an innovation beyond this many counts on any axis puts the observer at --observer-bandwidth [counts]",
      interval(0, 1e4, "(]"));
  add("--observer-fast-hold", c.fast_hold,
      "how long the observer stays at --observer-bandwidth after such an innovation [s]", interval(0, 10, "[]"));
  add("--observer-rest-arm-speed", c.rest_arm_speed,
      "the arm's estimated rate beyond which it is not at rest: the observer runs at --observer-bandwidth "
      "[rad/s]; 0: no such test",
      interval(0, 100, "[]"));
}

}  // namespace rdip::cli
