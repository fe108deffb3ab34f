// Options of the TQC agent (Kuznetsov et al. 2020). Defaults are sb3-contrib's TQC defaults;
// every size is configurable (the paper used fewer critics than the original five and a larger
// actor).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace rdip::tqc {

struct TqcOptions {
  int obs_size = 0;  // required
  int act_size = 1;
  std::vector<int> actor_hidden{256, 256};
  std::vector<int> critic_hidden{256, 256};
  int n_critics = 2;
  int n_quantiles = 25;            // M, per critic
  int quantiles_to_drop = 2;       // d, per critic: the top d*N pooled target atoms are dropped
  int batch_size = 256;
  float actor_lr = 3e-4f;
  float critic_lr = 3e-4f;
  float alpha_lr = 3e-4f;
  float gamma = 0.99f;
  float tau = 0.005f;              // Polyak factor of the target critics
  float initial_alpha = 1.0f;      // entropy coefficient at start (sb3: "auto" starts at 1)
  bool learn_alpha = true;         // automatic entropy tuning toward target_entropy
  float target_entropy = 0.0f;     // used when target_entropy_auto is false
  bool target_entropy_auto = true; // -dim(A)
  float log_std_min = -20.0f;
  float log_std_max = 2.0f;
  std::uint64_t seed = 0;
  // Behaviour cloning on a batch's demonstration columns (BatchView::demo_from; tqc/bc.h): the
  // weight times the critics' mean |Q| (TD3+BC's normalisation), or the weight where |Q| < 1. 0: off.
  float bc_weight = 0.0f;

  float resolved_target_entropy() const {
    return target_entropy_auto ? -static_cast<float>(act_size) : target_entropy;
  }
  int target_atoms() const { return n_critics * (n_quantiles - quantiles_to_drop); }

  // Bounds before allocation (issue 27): past these a network or a batch asks for more memory
  // than a machine here has; validate() refuses them and the CLIs check the same constants, so
  // that an absurd size is one line naming the option, never std::bad_alloc.
  static constexpr int kMaxLayerSize = 4096;
  static constexpr int kMaxHiddenLayers = 14;  // idl::PolicyWeights dims: input + 14 + output <= 16
  static constexpr int kMaxCritics = 64;
  static constexpr int kMaxQuantiles = 1024;
  static constexpr int kMaxBatch = 65536;

  // Every problem in words, naming the field and the allowed range; empty when valid.
  std::vector<std::string> validate() const;
};

}  // namespace rdip::tqc
