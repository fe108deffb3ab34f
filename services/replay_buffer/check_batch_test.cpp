// The buffer's validation of incoming transitions: what is stored, what is counted.
#include <gtest/gtest.h>

#include <cmath>

#include "fastdds/train.h"
#include "replay_buffer.h"

namespace rdip::replay_buffer {
namespace {

idl::TransitionBatch batch(int n, int obs = 3, int act = 1) {
  idl::TransitionBatch b;
  b.obs_size(static_cast<std::uint16_t>(obs));
  b.act_size(static_cast<std::uint16_t>(act));
  b.obs(std::vector<float>(n * obs, 0.5f));
  b.next_obs(std::vector<float>(n * obs, 0.5f));
  b.act(std::vector<float>(n * act, 0.25f));
  b.reward(std::vector<float>(n, 1.0f));
  b.terminal(std::vector<std::uint8_t>(n, 0));
  return b;
}

TEST(CheckBatch, AcceptsAWellFormedBatch) {
  const auto c = check_batch(batch(5), 3, 1, 100);
  EXPECT_EQ(c.size, 5);
  EXPECT_EQ(c.ok, std::vector<std::uint8_t>(5, 1));
  EXPECT_EQ(c.nonfinite + c.out_of_range, 0u);
}

TEST(CheckBatch, CountsNonFiniteAndOutOfRangeTransitions) {
  auto b = batch(6);
  b.obs()[0] = NAN;                // transition 0
  b.next_obs()[3 * 1 + 2] = INFINITY;  // transition 1
  b.reward()[2] = -INFINITY;       // transition 2
  b.act()[3] = 1.5f;               // transition 3: |action| > 1
  b.obs()[3 * 4] = 1e6f;           // transition 4: over obs_limit
  b.terminal()[5] = 7;             // transition 5: terminal not 0/1
  const auto c = check_batch(b, 3, 1, 100);
  EXPECT_EQ(c.nonfinite, 3u);
  EXPECT_EQ(c.out_of_range, 3u);
  EXPECT_EQ(c.ok, std::vector<std::uint8_t>(6, 0));
}

TEST(CheckBatch, RefusesAMalformedBatchWhole) {
  EXPECT_TRUE(check_batch(batch(4, 5), 3, 1, 100).ok.empty());  // wrong observation size
  auto b = batch(4);
  b.act().pop_back();  // sequences disagree
  const auto c = check_batch(b, 3, 1, 100);
  EXPECT_TRUE(c.ok.empty());
  EXPECT_EQ(c.out_of_range, 4u);
}

}  // namespace
}  // namespace rdip::replay_buffer
