// "Sampling does not allocate" (replay_store.h): after a warm-up batch of the largest size,
// add(), sample(), sample_prioritized() and update_priorities() make no heap allocation.
#include <gtest/gtest.h>

#include <vector>

#include "nn/alloc_counter.h"
#include "replay/replay_store.h"

namespace rdip::replay {
namespace {

TEST(ReplayAlloc, NoAllocationPerSampleOrPriorityUpdate) {
  PriorityOptions per;
  per.enabled = true;
  auto created = ReplayStore::create({10, 1}, 5000, per);
  ASSERT_TRUE(created.ok());
  ReplayStore s = std::move(created).value();
  std::vector<float> obs(10, 0.1f), next(10, 0.2f), td(256, 0.3f);
  const float act = 0.5f;
  for (int i = 0; i < 6000; ++i) ASSERT_TRUE(s.add(obs.data(), &act, 1.0f, next.data(), false).ok());
  Rng rng(1);
  Batch uniform, prioritized;
  s.sample(rng, 256, uniform);
  ASSERT_TRUE(s.sample_prioritized(rng, 256, 0.4, prioritized).ok());
  nn::testing::start_counting_allocations();
  for (int k = 0; k < 10; ++k) {
    s.sample(rng, 256, uniform);
    const bool ok = s.sample_prioritized(rng, 256, 0.4, prioritized).ok() &&
                    s.update_priorities(prioritized.ids.data(), td.data(), 256).ok() &&
                    s.add(obs.data(), &act, 1.0f, next.data(), false).ok();
    if (!ok) break;
    s.sample(rng, 100, uniform);  // smaller than the warm-up: no reallocation
  }
  EXPECT_EQ(nn::testing::stop_counting_allocations(), 0);
}

}  // namespace
}  // namespace rdip::replay
