// replay_buffer: the training plane's replay buffer service (replay_buffer.h). Every option can
// also come from a TOML/INI file (--config). Exit status: 0 stopped cleanly (snapshot written);
// 2 a config error, reported as one line before anything starts; 3 a failure while running.
#include <CLI/CLI.hpp>

#include <atomic>
#include <csignal>
#include <cstdio>

#include "bus/cli.h"
#include "replay_buffer.h"

namespace {
// Installed before the service exists, so that a signal during start-up is not fatal (the
// participant must be deleted): it is remembered and stops the service as soon as it runs.
std::atomic<rdip::replay_buffer::ReplayBuffer*> g_service{nullptr};
volatile std::sig_atomic_t g_stop_requested = 0;
extern "C" void on_signal(int) {
  g_stop_requested = 1;
  if (auto* s = g_service.load()) s->stop();
}
}  // namespace

int main(int argc, char** argv) {
  using namespace rdip::replay_buffer;
  BufferConfig c;
  CLI::App app{"rdip replay buffer: stores transitions from sim workers and serves minibatches to learners", "replay_buffer"};
  app.set_config("--config", "", "TOML/INI file with any of these options");
  rdip::bus::add_bus_options(app, c.bus);
  app.add_option("--name", c.name, "Name of this buffer (its key in statistics)")->capture_default_str();
  app.add_option("--obs-size", c.obs_size, "Observation size (10: scalar EP, 13: one-hot)")->capture_default_str();
  app.add_option("--act-size", c.act_size, "Action size")->capture_default_str();
  app.add_option("--capacity", c.capacity, "Ring capacity [transitions]")->capture_default_str();
  app.add_option("--obs-limit", c.obs_limit, "Largest |observation entry| accepted")->capture_default_str();
  app.add_option("--samples-per-insert", c.rate.samples_per_insert, "Sampled per inserted transitions (0: no rate limit)")->capture_default_str();
  app.add_option("--tolerance", c.rate.tolerance, "Rate limiter tolerance [sampled transitions]")->capture_default_str();
  app.add_option("--min-size", c.rate.min_size_to_sample, "Transitions stored before sampling starts")->capture_default_str();
  app.add_option("--snapshot", c.snapshot_path, "Snapshot file: restored on start when present, written periodically and on SIGTERM");
  app.add_option("--snapshot-every", c.snapshot_every_s, "Seconds between snapshots")->capture_default_str();
  app.add_option("--stats-every", c.stats_every_s, "Seconds between statistics")->capture_default_str();
  app.add_option("--seed", c.seed, "Sampling seed")->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    std::fprintf(stderr, "replay_buffer: %s\n", e.what());
    return 2;
  }
  if (auto p = c.validate(); !p.empty()) {
    std::fprintf(stderr, "replay_buffer: config: %s\n", rdip::join_problems(p).c_str());
    return 2;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  auto service = ReplayBuffer::create(c);
  if (!service) {
    std::fprintf(stderr, "replay_buffer: %s\n", service.message().c_str());
    return 2;
  }
  g_service = service->get();
  if (g_stop_requested) (*service)->stop();
  auto sum = (*service)->run();
  g_service = nullptr;
  if (!sum) {
    std::fprintf(stderr, "replay_buffer: %s\n", sum.message().c_str());
    return 3;
  }
  std::printf("replay_buffer: stopped: %llu stored, %llu inserted, %llu rejected (non-finite), %llu rejected (range), "
              "%llu sampled, %llu snapshots\n",
              static_cast<unsigned long long>(sum->size), static_cast<unsigned long long>(sum->inserted),
              static_cast<unsigned long long>(sum->rejected_nonfinite), static_cast<unsigned long long>(sum->rejected_range),
              static_cast<unsigned long long>(sum->sampled), static_cast<unsigned long long>(sum->snapshots));
  return 0;
}
