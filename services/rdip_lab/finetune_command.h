// `rdip-lab finetune POLICY --out NEW`: the policy fine-tuned on its closed-loop return by evolution
// strategies (libs/es; the return measured by the evaluator's reward episodes, libs/eval), by its
// exact gradient (--method apg, libs/apg) or by short-horizon actor-critic (--method shac,
// finetune_shac.cpp); the best policy by a validation reward on episodes of its own is kept.
#pragma once

#include <CLI/CLI.hpp>

namespace rdip::cli {

void add_finetune_command(CLI::App& app, int& exit_code);

}  // namespace rdip::cli
