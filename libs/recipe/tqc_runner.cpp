#include "recipe/tqc_runner.h"

#include <chrono>
#include <thread>

namespace rdip::recipe {

Result<trainer::TrainSummary> run_tqc_locally(const trainer::TrainConfig& config, bool resume,
                                              const std::function<void(const trainer::ProgressRow&)>& on_row,
                                              const trainer::LocalTrainer::CandidateFn& on_candidate,
                                              const std::atomic<bool>& halt) {
  auto created = trainer::LocalTrainer::create(config, resume);
  if (!created) return Error{created.message()};
  trainer::LocalTrainer& tr = *created;
  std::atomic<bool> running{true};
  // The trainer checks its stop flag every step.
  std::thread watcher([&] {
    while (running.load()) {
      if (halt.load()) tr.stop();
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  });
  auto summary = tr.run(on_row, on_candidate);
  running = false;
  watcher.join();
  return summary;
}

}  // namespace rdip::recipe
