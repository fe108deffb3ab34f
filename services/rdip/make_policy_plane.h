// `rdip make-policy --workers N`: the TQC stage's learner on the training plane (the replay
// buffer, the learner and N simulation workers as processes over DDS, plane_launcher.h), so a
// pool across machines serves it. The stage's training config becomes the services' options;
// its candidates are the learner's (LearnerConfig::candidate_every: the policy at the first batch
// at or past each multiple of transitions inserted), handed to the recipe as they appear. A
// resume continues from the learner's checkpoint and the buffer's snapshot: the workers run
// asynchronously, so unlike the in-process learner it is not bit-exact.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "bus/bus.h"
#include "recipe/tqc_runner.h"

namespace rdip::cli {

struct PlaneTqcOptions {
  int workers = 0;  // 0: in this process
  bus::BusOptions bus;  // bus/cli.h; with DDS-Security (rdip security init) the services join as its training roles
};

// What of `config` the plane's services cannot run (each naming the setting); empty if none.
std::vector<std::string> plane_problems(const trainer::TrainConfig& config, int workers);

// A runner for recipe::run. `log` gets the plane's messages (starts, restarts, stops).
recipe::TqcRunner plane_tqc_runner(const PlaneTqcOptions& options, std::function<void(const std::string&)> log);

}  // namespace rdip::cli
