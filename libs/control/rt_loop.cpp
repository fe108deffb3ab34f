#include "control/rt_loop.h"

#include <sched.h>
#include <sys/mman.h>

#include <cerrno>
#include <cstring>

namespace rdip::control {

std::int64_t monotonic_ns() {
  timespec t;
  clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}

namespace {
timespec to_timespec(std::int64_t ns) {
  return {static_cast<time_t>(ns / 1'000'000'000), static_cast<long>(ns % 1'000'000'000)};
}
std::int64_t to_ns(const timespec& t) {
  return static_cast<std::int64_t>(t.tv_sec) * 1'000'000'000 + t.tv_nsec;
}
}  // namespace

PeriodicTimer::PeriodicTimer(std::int64_t period_ns) : period_(period_ns) {
  next_ = to_timespec(monotonic_ns() + period_);
}

int PeriodicTimer::wait() {
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next_, nullptr) == EINTR) {
  }
  std::int64_t next = to_ns(next_) + period_;
  const std::int64_t now = monotonic_ns();
  int missed = 0;
  if (now > next) {  // this iteration starts after the following deadline: skip ahead
    missed = static_cast<int>((now - next) / period_) + 1;
    next += static_cast<std::int64_t>(missed) * period_;
    overruns_ += static_cast<std::uint64_t>(missed);
  }
  next_ = to_timespec(next);
  return missed;
}

void DurationHistogram::add(std::int64_t ns) {
  std::int64_t bin = ns / 1000;
  if (bin < 0) bin = 0;
  if (bin >= kBins) bin = kBins - 1;
  ++bins_[static_cast<std::size_t>(bin)];
  ++n_;
  if (ns > max_) max_ = ns;
}

std::int64_t DurationHistogram::quantile(double q) const {
  if (n_ == 0) return 0;
  const auto rank = static_cast<std::uint64_t>(q * static_cast<double>(n_ - 1)) + 1;
  std::uint64_t seen = 0;
  for (int b = 0; b < kBins; ++b) {
    seen += bins_[static_cast<std::size_t>(b)];
    if (seen >= rank) return static_cast<std::int64_t>(b) * 1000 + 500;
  }
  return max_;
}

void DurationHistogram::clear() {
  bins_.fill(0);
  n_ = 0;
  max_ = 0;
}

Status enable_realtime(int priority) {
  sched_param sp{};
  sp.sched_priority = priority;
  if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0)
    return Error{std::string("SCHED_FIFO refused: ") + std::strerror(errno)};
  if (mlockall(MCL_CURRENT | MCL_FUTURE) != 0) {
    const std::string why = std::strerror(errno);
    sp.sched_priority = 0;
    sched_setscheduler(0, SCHED_OTHER, &sp);
    return Error{"mlockall refused: " + why};
  }
  return Status::Ok();
}

Status pin_to_cpu(int cpu) {
  if (cpu < 0 || cpu >= CPU_SETSIZE) return Error{"cpu " + std::to_string(cpu) + " is out of range"};
  cpu_set_t set;
  CPU_ZERO(&set);
  CPU_SET(cpu, &set);
  if (sched_setaffinity(0, sizeof set, &set) != 0)
    return Error{"pinning to cpu " + std::to_string(cpu) + " refused: " + std::strerror(errno)};
  return Status::Ok();
}

}  // namespace rdip::control
