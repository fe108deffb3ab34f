// The TQC options (libs/tqc/options.h) on a command line, declared once: `rdip train` (both
// paths), the learner service and the launcher's argv for the learner use these two functions, so
// a flag cannot be spelled, bounded or defaulted differently on the way from `rdip train
// --workers` to the learner. Adding an option is one edit here (both functions, and the round
// trip in tqc_options_test.cpp fails until both are done).
//
//   --batch            batch_size            --lr               critic_lr, alpha_lr and actor_lr
//   --actor-hidden     actor_hidden          --actor-lr         actor_lr, where it differs (0: --lr)
//   --critic-hidden    critic_hidden         --gamma, --tau     gamma, tau
//   --critics          n_critics             --initial-alpha    initial_alpha
//   --quantiles        n_quantiles           --fixed-alpha      learn_alpha = false
//   --drop             quantiles_to_drop     --target-entropy   target_entropy(_auto): a number or auto
//
// Not here: obs_size and act_size (the environment's), seed (each binary's own --seed seeds more
// than the agent), log_std_min/max (fixed), bc_weight (--bc-weight goes with --demos, rdip train
// --local's). Defaults are TqcOptions' own.
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

#include "tqc/options.h"

namespace rdip::cli {

// The options declared, for a caller that adds checks of its own (the learner bounds --batch by
// the SampleBatch topic) or lists them (rdip train: the options a --resume takes from the run).
struct TqcCliOptions {
  CLI::Option* batch = nullptr;
  std::vector<CLI::Option*> all;
};

// Declares the options on `app`, each writing its field of `o` (which holds the defaults shown).
// The learning rates: --lr sets all three, then --actor-lr (declared after it, so its callback
// runs later) the actor's alone.
TqcCliOptions add_tqc_options(CLI::App& app, tqc::TqcOptions& o);

// The flags that give `o` to add_tqc_options's parser: every option, but --actor-lr,
// --initial-alpha, --fixed-alpha and --target-entropy only where they differ from the default (so
// that a plane run begun before the learner took them resumes: learner.args refuses an option
// given on one side only). Floats in their exact spelling. Precondition: alpha_lr == critic_lr
// (one flag sets both).
std::vector<std::string> tqc_argv(const tqc::TqcOptions& o);

}  // namespace rdip::cli
