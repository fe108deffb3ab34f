// The observation of Eq. (13), shared by the training environment (env::BatchEnv) and the
// deployed controller so that both build it the same way: sin/cos of theta, alpha, beta, the
// three rates times rate_scale, and the target EP (a scalar 0..3, or one-hot). `o` holds
// observation_size(encoding) floats. Trig is model::FastTrig in both (bit-identical inputs).
#pragma once

#include <cstdint>
#include <vector>

#include "model/dynamics.h"

namespace rdip::policy {

// How the target EP enters the observation (Eq. 13 prints a scalar). The values are the policy
// file's (docs/policy_format.md) and the demonstrations' (trainer/demos.h).
enum class EpEncoding : std::uint32_t {
  kScalar = 0,  // EP as a number 0..3, as printed
  kOneHot = 1,  // four 0/1 entries
};

// Observation length for an encoding: 9 state entries of Eq. (13) plus the EP part.
inline int observation_size(EpEncoding e) { return e == EpEncoding::kScalar ? 10 : 13; }

template <class Trig>
inline void write_observation(const model::State& x, int ep, EpEncoding encoding,
                              double rate_scale, float* o) {
  double s, c;
  Trig::sincos(x.theta, s, c);
  o[0] = static_cast<float>(s), o[1] = static_cast<float>(c);
  Trig::sincos(x.alpha, s, c);
  o[2] = static_cast<float>(s), o[3] = static_cast<float>(c);
  Trig::sincos(x.beta, s, c);
  o[4] = static_cast<float>(s), o[5] = static_cast<float>(c);
  o[6] = static_cast<float>(rate_scale * x.dtheta);
  o[7] = static_cast<float>(rate_scale * x.dalpha);
  o[8] = static_cast<float>(rate_scale * x.dbeta);
  if (encoding == EpEncoding::kScalar) {
    o[9] = static_cast<float>(ep);
  } else {
    for (int j = 0; j < 4; ++j) o[9 + j] = j == ep ? 1.0f : 0.0f;
  }
}

// The RDIP's mirror symmetry: Eq. (6) is odd in (state, u), the targets' angles 0 and pi are
// their own mirror images (mod 2 pi) and Eq. (16) is even, so (x, u) -> (-x, -u) maps
// trajectories onto trajectories of the same reward. In the observation it negates the sines and
// the rates (these coordinates) and keeps the cosines and the target; the action is negated.
inline std::vector<int> mirror_coordinates() { return {0, 2, 4, 6, 7, 8}; }

}  // namespace rdip::policy
