// The exported deterministic policy: the actor's trunk and the mean rows of its last layer,
// action = tanh(mean) in [-1, 1], with what a runtime needs to build the observation and scale
// the action. The file format is documented in docs/policy_format.md; the workers and the
// controller load it without the critics. Policy::act is not thread-safe (one workspace);
// copies are independent.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/result.h"
#include "nn/mlp.h"

namespace rdip::tqc {

class Agent;

struct PolicyInfo {
  enum class EpEncoding : std::uint32_t { kScalar = 0, kOneHot = 1 };  // as libs/env's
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
  // The deterministic actor of `agent`.
  static Policy from_agent(const Agent& agent, const PolicyInfo& info);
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

// The reverse of Policy::from_agent: the agent's actor becomes `policy` (its trunk and mean
// rows), with the log-std rows of the last layer set to the constant `log_std` (weights 0) —
// the exported file has no spread to restore. The critics, targets and optimiser state are left
// as they are. Errors: the policy's layer sizes differ from the actor's (naming both); the agent
// is unchanged then.
Status init_actor(Agent& agent, const Policy& policy, float log_std);

}  // namespace rdip::tqc
