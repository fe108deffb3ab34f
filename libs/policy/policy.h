// The deployable policy, what every producer (TQC's export, distillation, ES, SHAC) writes and
// every consumer (controller, evaluator, planner) reads: a deterministic network, action =
// tanh(mlp(obs)) in [-1, 1], with what a runtime needs to build the observation
// (policy/observation.h) and scale the action. The file format is documented in
// docs/policy_format.md; the workers and the controller load it without any training code.
// Policy::act is not thread-safe (one workspace); copies are independent.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/result.h"
#include "nn/mlp.h"
#include "policy/observation.h"

namespace rdip::policy {

struct PolicyInfo {
  EpEncoding ep_encoding = EpEncoding::kScalar;
  float rate_scale = 1.0f;  // observation rates were multiplied by this in training
  float u_max = 50.0f;      // action 1 means u = u_max [rad/s^2]
  std::string notes;        // free text: training run, updates, evaluation
};

class Policy {
 public:
  // Errors: unreadable file, wrong magic or version, truncated data, checksum mismatch,
  // inconsistent shapes; each message names the file and what is wrong.
  static Result<Policy> load(const std::string& path);
  // The network as it is (its output is the pre-tanh action), as a producer made it
  // (tqc::export_policy, ...).
  static Policy from_mlp(nn::Mlp<float> mlp, PolicyInfo info) { return Policy(std::move(mlp), std::move(info)); }
  // The do-nothing baseline: action 0 for every observation (a one-unit network of zeros).
  static Policy zero(int obs_size, int act_size, const PolicyInfo& info = {});

  Status save(const std::string& path) const;
  // The file's bytes (what save writes).
  std::vector<std::uint8_t> serialize() const;

  int obs_size() const { return static_cast<int>(mlp_.shape().input); }
  int act_size() const { return static_cast<int>(mlp_.shape().output); }
  const PolicyInfo& info() const { return info_; }
  const nn::Mlp<float>& mlp() const { return mlp_; }
  nn::Mlp<float>& mlp() { return mlp_; }  // for training it further (tqc/distill.h)
  void set_notes(std::string notes) { info_.notes = std::move(notes); }

  // actions (act_size x n) = tanh(mlp(obs)) for obs (obs_size x n).
  void act(const float* obs, int n, float* actions);

 private:
  Policy(nn::Mlp<float> mlp, PolicyInfo info) : mlp_(std::move(mlp)), info_(std::move(info)) {}
  nn::Mlp<float> mlp_;
  PolicyInfo info_;
};

// The network's parameters as one vector (nn::Mlp's order), for optimisers that search in them
// (libs/es), and back; set_params takes a vector of exactly that size.
std::vector<float> get_params(const Policy& p);
void set_params(Policy& p, const std::vector<float>& theta);

}  // namespace rdip::policy
