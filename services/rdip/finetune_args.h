// The arguments of `rdip finetune` (finetune_command.cpp) and the parameter copies its methods
// share (finetune_shac.cpp).
#pragma once

#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "deployed_path.h"
#include "es/es.h"
#include "tqc/policy.h"

namespace rdip::cli {

struct FinetuneArgs {
  std::string policy, out;
  es::EsOptions es;
  int iterations = 200;
  int episodes = 32;             // per evaluation of a perturbation
  int episode_steps = 600;
  double at_equilibrium = 0.25;  // of the training episodes, at rest near an equilibrium
  double at_target = 0.0;        // of the training episodes, near their own target (recoveries)
  double target_rate = 0.5;      // those starts' rates within +- this [rad/s]
  bool lqr_catch = false;
  DeployedPathArgs path;         // the training episodes' sensing path (validation: the model's)
  double param_spread = 0.0;     // the training episodes' parameters off by up to this share
  int validate_every = 10;
  int validate_episodes = 400;
  std::uint64_t validate_seed = 777000001;
  bool resume = false;
  std::string keep = "best";     // best: the best validation so far; last: the last validated iterate
  std::string method = "es";     // es: evolution strategies; apg: the analytic gradient; shac: with a critic
  double adjoint_clip = 0.0;     // apg: cap on each episode's adjoint norm (0: exact)
  // shac (libs/apg/shac.h): --episodes run side by side, each --episode-steps long
  int window = 100;              // agent steps per update
  int warmup = 2000;             // critic-only iterations before the actor learns
  double actor_lr = 1e-5;
  double critic_lr = 3e-4;
  double gamma = 0.99;
};

inline void set_params(tqc::Policy& p, const std::vector<float>& theta) {
  auto dst = p.mlp().params();
  for (nn::Index i = 0; i < dst.size(); ++i) dst[i] = theta[static_cast<std::size_t>(i)];
}

inline std::vector<float> get_params(const tqc::Policy& p) {
  const auto src = p.mlp().params();
  return {src.data(), src.data() + src.size()};
}

// On --resume: the curve file cut back to the resumed state's iteration (a run killed between
// saves wrote rows past it); the header stays.
inline void cut_curve(const std::string& path, long long iteration) {
  std::ifstream old_curve(path);
  std::string text, line;
  for (int row = 0; std::getline(old_curve, line); ++row)
    if (row == 0 || std::stoll(line.substr(0, line.find(','))) <= iteration) text += line + "\n";
  old_curve.close();
  std::ofstream(path, std::ios::trunc) << text;
}

}  // namespace rdip::cli
