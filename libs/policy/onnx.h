// The exported policy (docs/policy_format.md) as an ONNX model, so that other runtimes can run it
// (issue 7): input "obs" float [batch, obs_size], output "action" float [batch, act_size] in
// [-1, 1], the same function as Policy::act: Gemm (+ Relu) per hidden layer, Gemm, Tanh.
// Opset 13; what a runtime needs to build the observation and scale the action is in the
// model's metadata (ep_encoding, rate_scale, u_max, notes).
//
// OnnxPolicy reads such a file back and evaluates its graph as stored, node by node (Gemm, Relu,
// Tanh: the operators the exporter writes), after onnx::checker accepted it: the test that the
// graph gives the same actions, with no ONNX runtime in Debian 12.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "core/result.h"
#include "policy/policy.h"

namespace rdip::policy {

// Writes the model atomically. Errors: the file cannot be written.
Status export_onnx(const Policy& policy, const std::string& path);

class OnnxPolicy {
 public:
  // Errors: unreadable file, not an ONNX model, rejected by onnx::checker, an operator or
  // attribute outside what the exporter writes, inconsistent shapes.
  static Result<OnnxPolicy> load(const std::string& path);

  int obs_size() const { return obs_size_; }
  int act_size() const { return act_size_; }
  const std::map<std::string, std::string>& metadata() const { return metadata_; }
  int opset() const { return opset_; }

  // actions (act_size x n, column per observation) for obs (obs_size x n), as Policy::act.
  void act(const float* obs, int n, float* actions) const;

 private:
  struct Node {
    enum class Op { kGemm, kRelu, kTanh } op;
    int in = 0, out = 0;       // Gemm: weight [out, in] row-major, bias [out]
    std::vector<float> w, b;
  };
  std::vector<Node> nodes_;
  int obs_size_ = 0, act_size_ = 0, opset_ = 0;
  std::map<std::string, std::string> metadata_;
};

}  // namespace rdip::policy
