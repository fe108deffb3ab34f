// Policy weights over DDS in chunks (idl::PolicyWeights, at most kPolicyChunkFloats floats
// each): split_policy() cuts a parameter vector into the samples the learner writes; a
// PolicyAssembler on the worker side puts the latest complete version back together.
// Not thread-safe.
#pragma once

#include <cstdint>
#include <vector>

#include "fastdds/train.h"

namespace rdip::bus {

std::vector<idl::PolicyWeights> split_policy(const float* params, std::size_t n, const std::vector<std::uint32_t>& dims,
                                             std::uint32_t version, std::uint64_t updates);

class PolicyAssembler {
 public:
  // Takes one chunk; true when it completes a version newer than the last complete one. A
  // chunk with inconsistent fields (offset, sizes, non-finite weights) is counted in rejected().
  bool add(const idl::PolicyWeights& chunk);
  std::uint32_t version() const { return version_; }    // of params(); 0 before the first
  std::uint32_t latest_seen() const { return latest_; }  // newest version of any chunk seen
  std::uint64_t updates() const { return updates_; }
  const std::vector<float>& params() const { return params_; }
  const std::vector<std::uint32_t>& dims() const { return dims_; }
  std::uint64_t rejected() const { return rejected_; }

 private:
  std::vector<idl::PolicyWeights> chunks_;  // latest chunk by index
  std::vector<float> params_;
  std::vector<std::uint32_t> dims_;
  std::uint32_t version_ = 0, latest_ = 0;
  std::uint64_t updates_ = 0, rejected_ = 0;
};

}  // namespace rdip::bus
