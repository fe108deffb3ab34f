// A small random policy for libs/apg's tests: one-hot EP, rates scaled by 0.1 (the shipped
// policies' observation), the actor of a fresh TQC agent.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "policy/policy.h"
#include "tqc/agent.h"
#include "tqc/export.h"

namespace rdip::apg::testing {

inline policy::Policy random_policy(std::uint64_t seed, std::vector<int> hidden = {16, 16}, int obs_size = 13) {
  tqc::TqcOptions o;
  o.obs_size = obs_size;
  o.actor_hidden = std::move(hidden);
  o.critic_hidden = {8};
  o.batch_size = 4;
  o.seed = seed;
  policy::PolicyInfo info;
  info.ep_encoding = policy::EpEncoding::kOneHot;
  info.rate_scale = 0.1f;
  return tqc::export_policy(std::move(tqc::Agent::create(o)).value(), info);
}

inline std::vector<float> params(const policy::Policy& p) {
  const auto src = p.mlp().params();
  return {src.data(), src.data() + src.size()};
}

inline policy::Policy with_params(const policy::Policy& p, const std::vector<float>& theta) {
  policy::Policy q = p;
  auto dst = q.mlp().params();
  for (nn::Index i = 0; i < dst.size(); ++i) dst[i] = theta[static_cast<std::size_t>(i)];
  return q;
}

}  // namespace rdip::apg::testing
