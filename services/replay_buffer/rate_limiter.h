// The samples-per-insert rate limiter of Reverb (rate_limiter.h, SampleToInsertRatio): inserts
// and samples (counted in transitions) are kept near `samples_per_insert` sampled transitions per
// inserted one, within `tolerance` sampled transitions either way, once `min_size_to_sample`
// transitions have been inserted. Before that, inserts always pass and samples never do.
//   diff = inserts * spi - samples, offset = min_size_to_sample * spi
//   insert of n allowed  when inserts + n <= min_size_to_sample or diff + n * spi <= offset + tolerance
//   sample of n allowed  when inserts >= min_size_to_sample and diff - n >= offset - tolerance
// samples_per_insert = 0 turns the ratio off: inserts always pass, samples pass once
// min_size_to_sample is reached. Not thread-safe (the buffer's one loop owns it).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace rdip::replay_buffer {

struct RateLimiterOptions {
  double samples_per_insert = 0;   // sampled transitions per inserted transition; 0: off
  double tolerance = 0;            // [sampled transitions] either side of the ratio
  std::uint64_t min_size_to_sample = 1000;

  std::vector<std::string> validate() const;
};

class RateLimiter {
 public:
  explicit RateLimiter(const RateLimiterOptions& o) : o_(o) {}
  bool can_insert(std::uint64_t n) const;
  bool can_sample(std::uint64_t n) const;
  void inserted(std::uint64_t n) { inserts_ += n; }
  void sampled(std::uint64_t n) { samples_ += n; }
  // Restores the counts (from a snapshot).
  void set_counts(std::uint64_t inserts, std::uint64_t samples) { inserts_ = inserts, samples_ = samples; }
  std::uint64_t inserts() const { return inserts_; }
  std::uint64_t samples() const { return samples_; }

 private:
  double diff() const { return static_cast<double>(inserts_) * o_.samples_per_insert - static_cast<double>(samples_); }
  RateLimiterOptions o_;
  std::uint64_t inserts_ = 0, samples_ = 0;
};

}  // namespace rdip::replay_buffer
