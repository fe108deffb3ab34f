#include "core/fork_join.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <thread>
#include <vector>

namespace rdip {
namespace {

TEST(ForkJoin, EveryJobRunsOnceInEveryCall) {
  for (int threads : {1, 2, 3}) {
    ForkJoin pool(threads);
    EXPECT_EQ(pool.threads(), threads);
    for (int jobs : {0, 1, 2, 5}) {
      for (int call = 0; call < 200; ++call) {
        std::vector<std::atomic<int>> ran(static_cast<std::size_t>(jobs));
        pool.run(jobs, [&](int job) { ran[static_cast<std::size_t>(job)].fetch_add(1); });
        for (int j = 0; j < jobs; ++j) ASSERT_EQ(ran[static_cast<std::size_t>(j)].load(), 1) << threads << " threads, job " << j;
      }
    }
  }
}

// With two jobs that each wait for the other to start, the call finishes only if they run at
// the same time: the helper really takes a job.
TEST(ForkJoin, TwoThreadsRunTwoJobsAtOnce) {
  ForkJoin pool(2);
  std::atomic<int> started{0};
  std::set<std::thread::id> ids;
  std::mutex mu;
  bool both = true;
  pool.run(2, [&](int) {
    {
      std::lock_guard<std::mutex> lock(mu);
      ids.insert(std::this_thread::get_id());
    }
    started.fetch_add(1);
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (started.load() < 2)
      if (std::chrono::steady_clock::now() > deadline) {
        both = false;
        break;
      }
  });
  EXPECT_TRUE(both) << "the second job did not start while the first ran";
  EXPECT_EQ(ids.size(), 2u);
}

}  // namespace
}  // namespace rdip
