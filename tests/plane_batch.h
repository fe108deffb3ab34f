// A valid TransitionBatch of n transitions (10 observations, 1 action each), as a sim_worker
// sends them, named by `worker`: plane_buffer_test's and plane_intruder's stand-in for a
// worker's batch.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "fastdds/train.h"

namespace rdip::test {

inline idl::TransitionBatch transition_batch(int n, const std::string& worker) {
  idl::TransitionBatch b;
  b.worker(worker);
  b.obs_size(10);
  b.act_size(1);
  b.obs(std::vector<float>(n * 10, 0.5f));
  b.next_obs(std::vector<float>(n * 10, 0.25f));
  b.act(std::vector<float>(n, 0.5f));
  b.reward(std::vector<float>(n, 1.0f));
  b.terminal(std::vector<std::uint8_t>(n, 0));
  return b;
}

}  // namespace rdip::test
