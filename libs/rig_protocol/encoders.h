// Encoder counts <-> angles and the bridge's backward-difference rate estimate (docs/rig_protocol.md).
// Resolutions are the paper's (§2): 20000 counts/rev on the arm, 8192 on pendulum 1, 4096 on
// pendulum 2. Angles use the paper's convention; the rig's counts are zero at power-up, so the
// bridge adds the configured angle at zero counts (alpha = -pi: the pendulums hang down).
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

#include "core/constants.h"

namespace rdip::rig {

struct EncoderSpec {
  int counts_theta = 20000;
  int counts_alpha = 8192;
  int counts_beta = 4096;
};

inline double counts_to_angle(std::int32_t counts, int per_rev) {
  return counts * (kTwoPi / per_rev);
}
// The count an ideal quadrature encoder reports at `angle` (floor: a count changes at each edge).
inline std::int32_t angle_to_counts(double angle, int per_rev) {
  return static_cast<std::int32_t>(std::floor(angle * per_rev / kTwoPi));
}

// Rate by a windowed backward difference over the last `window` samples' rig timestamps:
// rate = (angle[k] - angle[k-w]) / (t[k] - t[k-w]). Quantisation noise falls as 1/w and the delay
// is about w/2 samples; w = 1 is the plain finite difference. Fixed capacity, no allocation.
class RateEstimator {
 public:
  static constexpr int kMaxWindow = 64;
  explicit RateEstimator(int window = 10) : window_(window < 1 ? 1 : window > kMaxWindow - 1 ? kMaxWindow - 1 : window) {}
  // Returns the rate after adding (t_ns, angle); 0 until two samples are in.
  double add(std::int64_t t_ns, double angle) {
    t_[head_] = t_ns;
    a_[head_] = angle;
    const int n = filled_ < window_ ? filled_ : window_;
    const int old = (head_ - n + kMaxWindow) % kMaxWindow;
    head_ = (head_ + 1) % kMaxWindow;
    if (filled_ < kMaxWindow) ++filled_;
    if (n == 0) return 0.0;
    const double dt = 1e-9 * static_cast<double>(t_ns - t_[old]);
    return dt > 0 ? (angle - a_[old]) / dt : 0.0;
  }
  void reset() { filled_ = 0; head_ = 0; }

 private:
  int window_;
  int head_ = 0, filled_ = 0;
  std::array<std::int64_t, kMaxWindow> t_{};
  std::array<double, kMaxWindow> a_{};
};

}  // namespace rdip::rig
