// `rdip-lab finetune --method shac`: short-horizon actor-critic (libs/apg/shac.h) with the finetune
// command's validation, kept policy, curve and exact resume (state in OUT.shac).
#pragma once

#include "finetune_args.h"

namespace rdip::cli {

int run_finetune_shac(const FinetuneArgs& a);

}  // namespace rdip::cli
