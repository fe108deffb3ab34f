#include "core/fork_join.h"

#include <cassert>

namespace rdip {

ForkJoin::ForkJoin(int threads) {
  for (int i = 1; i < threads; ++i) helpers_.emplace_back([this] { helper_loop(); });
}

ForkJoin::~ForkJoin() {
  {
    std::lock_guard<std::mutex> lock(mu_);
    quit_ = true;
  }
  wake_.notify_all();
  for (auto& t : helpers_) t.join();
}

// Takes and runs jobs of call `generation` until none is left (or a later call has begun).
void ForkJoin::claim(std::uint32_t generation) {
  std::uint64_t c = call_.load(std::memory_order_acquire);
  for (;;) {
    const auto gen = static_cast<std::uint32_t>(c >> (2 * kJobBits));
    const std::uint64_t jobs = (c >> kJobBits) & kJobMask, next = c & kJobMask;
    if (gen != generation || next >= jobs) return;
    if (!call_.compare_exchange_weak(c, c + 1, std::memory_order_acq_rel, std::memory_order_acquire)) continue;
    fn_(ctx_, static_cast<int>(next));
    done_.fetch_add(1, std::memory_order_release);
    c = call_.load(std::memory_order_acquire);
  }
}

void ForkJoin::run_erased(int jobs, Fn fn, void* ctx) {
  assert(jobs <= static_cast<int>(kJobMask));
  if (jobs <= 0) return;
  if (helpers_.empty() || jobs == 1) {
    for (int job = 0; job < jobs; ++job) fn(ctx, job);
    return;
  }
  // No helper is inside a job now (the last call's jobs are all done), so these may change.
  fn_ = fn, ctx_ = ctx;
  done_.store(0, std::memory_order_relaxed);
  const auto gen = static_cast<std::uint32_t>((call_.load(std::memory_order_relaxed) >> (2 * kJobBits)) + 1);
  call_.store((static_cast<std::uint64_t>(gen) << (2 * kJobBits)) | (static_cast<std::uint64_t>(jobs) << kJobBits),
              std::memory_order_release);
  {
    std::lock_guard<std::mutex> lock(mu_);
    published_ = gen;
  }
  wake_.notify_all();
  claim(gen);
  // What is left runs on a helper: wait for it, spinning briefly, then giving the core away.
  for (int spins = 0; done_.load(std::memory_order_acquire) < jobs; ++spins)
    if (spins > 2000) std::this_thread::yield();
}

void ForkJoin::helper_loop() {
  std::uint32_t seen = 0;
  for (;;) {
    {
      std::unique_lock<std::mutex> lock(mu_);
      wake_.wait(lock, [&] { return quit_ || published_ != seen; });
      if (quit_) return;
      seen = published_;
    }
    claim(seen);
  }
}

}  // namespace rdip
