#include "rate_limiter.h"

#include <cmath>

namespace rdip::replay_buffer {

std::vector<std::string> RateLimiterOptions::validate() const {
  std::vector<std::string> p;
  if (!(samples_per_insert >= 0) || !std::isfinite(samples_per_insert))
    p.push_back("samples_per_insert must be >= 0 (0: no rate limit), got " + std::to_string(samples_per_insert));
  if (!(tolerance >= 0) || !std::isfinite(tolerance))
    p.push_back("tolerance must be >= 0, got " + std::to_string(tolerance));
  if (samples_per_insert > 0 && tolerance < samples_per_insert)
    p.push_back("tolerance must be >= samples_per_insert (" + std::to_string(samples_per_insert) +
                ") or inserts and samples can deadlock");
  return p;
}

bool RateLimiter::can_insert(std::uint64_t n) const {
  if (o_.samples_per_insert == 0 || inserts_ + n <= o_.min_size_to_sample) return true;
  const double offset = static_cast<double>(o_.min_size_to_sample) * o_.samples_per_insert;
  return diff() + static_cast<double>(n) * o_.samples_per_insert <= offset + o_.tolerance;
}

bool RateLimiter::can_sample(std::uint64_t n) const {
  if (inserts_ < o_.min_size_to_sample) return false;
  if (o_.samples_per_insert == 0) return true;
  const double offset = static_cast<double>(o_.min_size_to_sample) * o_.samples_per_insert;
  return diff() - static_cast<double>(n) >= offset - o_.tolerance;
}

}  // namespace rdip::replay_buffer
