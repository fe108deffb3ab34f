// The learner's command line, apart from its main() so that a test can parse what the plane's
// launcher writes (tests/plane_argv_test.cpp): the bus options (bus/cli.h), the TQC options
// (cli/tqc_options.h, the same declaration as rdip train's) and the learner's own.
#pragma once

#include <CLI/CLI.hpp>

#include <string>

#include "learner.h"

namespace rdip::learner {

struct LearnerArgs {
  LearnerConfig config;
  std::string ep_encoding = "scalar";
};

// Declares every option on `app`, each writing its field of `a`.
void add_learner_options(CLI::App& app, LearnerArgs& a);

// After the parse: the observation size from --ep-encoding, the run's options (learner.args) from
// `app`, and the cross-option checks; the first problem in words, empty when none.
std::string finish_learner_config(const CLI::App& app, LearnerArgs& a);

}  // namespace rdip::learner
