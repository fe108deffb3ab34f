// What the training plane's launcher (plane_launcher.cpp) tells the learner: its command line,
// less the binary and the bus options. The TQC options are cli/tqc_options.h's, the ones the
// learner's parser (services/learner/learner_options.h) declares; plane_argv_test.cpp parses
// this with it and compares every field.
#pragma once

#include <string>
#include <vector>

#include "plane_launcher.h"

namespace rdip::cli {

// The learner checkpoints at least this often inside the plane, whatever --checkpoint-every says
// (which also paces the buffer's snapshots, far costlier): a dead learner is restarted from its
// checkpoint and loses at most this many seconds of updates.
inline constexpr double kLearnerCheckpointMaxS = 60;

std::vector<std::string> learner_args(const PlaneLaunch& l);

}  // namespace rdip::cli
