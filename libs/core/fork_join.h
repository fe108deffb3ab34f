// A fixed set of helper threads that run the jobs of one call beside the caller: for a handful
// of coarse, independent jobs per call (a TQC update's critics), where a general thread pool's
// queue and futures would allocate. Jobs 0..n-1 are claimed in turn by the caller and the
// helpers; run() returns when every job has finished. Which thread runs which job is not fixed,
// so a job must write only its own outputs: then the result does not depend on the threads.
// run() does not allocate. One caller at a time (not reentrant); the helpers sleep between calls.
// At most 65535 jobs per call. On a machine whose cores are taken by other work the caller runs
// the jobs no helper has taken: a call is never slower than the caller alone by more than the
// jobs a preempted helper holds.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <type_traits>
#include <thread>
#include <vector>

namespace rdip {

class ForkJoin {
 public:
  // threads >= 1 in all, the caller included (1: every job on the caller, no helper thread).
  explicit ForkJoin(int threads);
  ~ForkJoin();
  ForkJoin(const ForkJoin&) = delete;
  ForkJoin& operator=(const ForkJoin&) = delete;

  int threads() const { return static_cast<int>(helpers_.size()) + 1; }

  // f(int job) for job in [0, jobs).
  template <class F>
  void run(int jobs, F&& f) {
    run_erased(jobs, [](void* ctx, int job) { (*static_cast<std::remove_reference_t<F>*>(ctx))(job); }, &f);
  }

 private:
  using Fn = void (*)(void*, int);
  void run_erased(int jobs, Fn fn, void* ctx);
  void claim(std::uint32_t generation);
  void helper_loop();

  // The call in progress, in one word: generation (32 bits) | jobs (16) | next job (16). A
  // helper takes a job by compare-and-swap on it, so one that wakes late never takes a job of a
  // later call, and the caller never waits for a helper that took nothing.
  static constexpr std::uint64_t kJobBits = 16, kJobMask = (1u << kJobBits) - 1;
  std::atomic<std::uint64_t> call_{0};
  std::atomic<int> done_{0};  // jobs of the current call finished
  Fn fn_ = nullptr;           // written before call_ publishes the call, read after a claim
  void* ctx_ = nullptr;

  std::vector<std::thread> helpers_;
  std::mutex mu_;
  std::condition_variable wake_;
  std::uint32_t published_ = 0;  // the latest generation, guarded by mu_ (the helpers' wake-up)
  bool quit_ = false;            // guarded by mu_
};

}  // namespace rdip
