// What every 1 kHz loop of the real-time plane needs: absolute-deadline sleeping
// (clock_nanosleep on CLOCK_MONOTONIC, next += period), overrun counting, a period histogram
// with quantiles (fixed storage: nothing allocates in the loop), SCHED_FIFO + mlockall when
// permitted. Single-threaded use per object. (A service's stop on SIGINT/SIGTERM:
// core/stop_signal.h.)
#pragma once

#include <time.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <string>

#include "core/result.h"

namespace rdip::control {

std::int64_t monotonic_ns();

// Sleeps to absolute deadlines start + k * period. wait() returns how many deadlines were
// missed (0 when on time): after an overrun the schedule skips ahead, it does not burst.
class PeriodicTimer {
 public:
  explicit PeriodicTimer(std::int64_t period_ns);
  int wait();
  std::int64_t period_ns() const { return period_; }
  std::uint64_t overruns() const { return overruns_; }

 private:
  std::int64_t period_;
  timespec next_{};
  std::uint64_t overruns_ = 0;
};

// Histogram of loop periods (or latencies) at 1 us resolution up to 100 ms (above: the last bin).
class DurationHistogram {
 public:
  static constexpr int kBins = 100'000;
  void add(std::int64_t ns);
  // The q-quantile (0..1) in ns at bin resolution; 0 when empty.
  std::int64_t quantile(double q) const;
  std::int64_t max() const { return max_; }
  std::uint64_t count() const { return n_; }
  void clear();

 private:
  std::array<std::uint32_t, kBins> bins_{};
  std::uint64_t n_ = 0;
  std::int64_t max_ = 0;
};

// SCHED_FIFO at `priority` and mlockall(MCL_CURRENT | MCL_FUTURE); an error says which failed
// (the caller warns and runs on without). Call before starting the loop.
Status enable_realtime(int priority);

// Pins the calling thread to one CPU (sched_setaffinity); threads it creates afterwards inherit
// the mask, threads created before keep theirs. An error names the CPU and why (the caller
// warns and runs on unpinned).
Status pin_to_cpu(int cpu);

}  // namespace rdip::control
