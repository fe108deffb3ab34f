#include "rate_limiter.h"

#include <gtest/gtest.h>

#include "core/rng.h"

namespace rdip::replay_buffer {
namespace {

TEST(RateLimiter, NoSamplesBeforeMinSize) {
  RateLimiter r({.samples_per_insert = 4, .tolerance = 100, .min_size_to_sample = 10});
  EXPECT_FALSE(r.can_sample(1));
  r.inserted(9);
  EXPECT_FALSE(r.can_sample(1));
  r.inserted(1);
  EXPECT_TRUE(r.can_sample(1));
}

// Whatever order a greedy inserter and a greedy sampler take turns in, the ratio stays within
// the tolerance and neither starves.
TEST(RateLimiter, KeepsTheRatioWithinTheTolerance) {
  const RateLimiterOptions o{.samples_per_insert = 8, .tolerance = 64, .min_size_to_sample = 100};
  RateLimiter r(o);
  Rng rng(3);
  for (int i = 0; i < 100000; ++i) {
    if (rng.uniform() < 0.5) {
      if (r.can_insert(4)) r.inserted(4);
    } else if (r.can_sample(32)) {
      r.sampled(32);
    }
    if (r.inserts() > o.min_size_to_sample) {
      const double expected = static_cast<double>(r.inserts() - o.min_size_to_sample) * o.samples_per_insert;
      EXPECT_LE(std::abs(static_cast<double>(r.samples()) - expected), o.tolerance + 4 * o.samples_per_insert + 32);
    }
  }
  EXPECT_GT(r.inserts(), 1000u);
  EXPECT_GT(r.samples(), 8000u);
}

TEST(RateLimiter, ZeroRatioIsOff) {
  RateLimiter r({.samples_per_insert = 0, .tolerance = 0, .min_size_to_sample = 5});
  for (int i = 0; i < 10; ++i) EXPECT_TRUE(r.can_insert(1000));
  r.inserted(5);
  r.sampled(1'000'000);
  EXPECT_TRUE(r.can_sample(1000));
}

TEST(RateLimiter, ValidateNamesTheField) {
  EXPECT_FALSE(RateLimiterOptions{.samples_per_insert = -1}.validate().empty());
  const RateLimiterOptions tight{.samples_per_insert = 8, .tolerance = 1};
  EXPECT_FALSE(tight.validate().empty());
  const RateLimiterOptions fine{.samples_per_insert = 8, .tolerance = 8};
  EXPECT_TRUE(fine.validate().empty());
}

}  // namespace
}  // namespace rdip::replay_buffer
