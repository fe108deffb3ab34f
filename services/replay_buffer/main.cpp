// replay_buffer: the training plane's replay buffer service (replay_buffer.h). Every option can
// also come from a TOML/INI file (--config).
// Exit status (docs/services.md): 0 stopped cleanly (snapshot written); 2 a config error,
// reported as one line before anything starts; 3 a failure while running.
#include <CLI/CLI.hpp>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>

#include "core/command_line.h"
#include "core/format.h"
#include "bus/cli.h"
#include "core/service_main.h"
#include "replay_buffer.h"

int main(int argc, char** argv) {
  using namespace rdip::replay_buffer;
  BufferConfig c;
  CLI::App app{"rdip replay buffer: stores transitions from sim workers and serves minibatches to learners", "replay_buffer"};
  app.set_config("--config", "", "TOML/INI file with any of these options");
  rdip::bus::add_bus_options(app, c.bus, "buffer");
  app.add_option("--name", c.name, "Name of this buffer (its key in statistics)")->capture_default_str()->check(rdip::text_length(1, 63));
  app.add_option("--obs-size", c.obs_size, "Observation size (10: scalar EP, 13: one-hot)")->capture_default_str()->check(rdip::in_range(1, 16));  // idl kMaxObsSize
  app.add_option("--act-size", c.act_size, "Action size")->capture_default_str()->check(rdip::in_range(1, 4));  // idl kMaxActSize
  app.add_option("--capacity", c.capacity, "Ring capacity [transitions]")->capture_default_str()->check(rdip::in_range(1, 1 << 28));
  app.add_option("--obs-limit", c.obs_limit, "Largest |observation entry| accepted")->capture_default_str()->check(rdip::positive());
  app.add_option("--samples-per-insert", c.rate.samples_per_insert, "Sampled per inserted transitions (0: no rate limit)")->capture_default_str()->check(rdip::finite_at_least(0));
  app.add_option("--tolerance", c.rate.tolerance, "Rate limiter tolerance [sampled transitions] (at least --samples-per-insert)")->capture_default_str()->check(rdip::finite_at_least(0));
  app.add_option("--min-size", c.rate.min_size_to_sample, "Transitions stored before sampling starts")
      ->capture_default_str()
      ->check(rdip::whole_number());
  app.add_flag("--prioritized", c.per.enabled, "Proportional prioritized sampling (Schaul et al. 2016) instead of uniform");
  app.add_option("--per-alpha", c.per.alpha, "With --prioritized: priority exponent alpha")->capture_default_str()->check(rdip::in_range(0, 1));
  app.add_option("--per-beta", c.per.beta0, "With --prioritized: importance-sampling exponent beta at the start")->capture_default_str()->check(rdip::in_range(0, 1));
  app.add_option("--per-beta-updates", c.per.beta_updates, "With --prioritized: batches served over which beta rises to 1")->capture_default_str()->check(rdip::finite_at_least(1));
  app.add_option("--per-eps", c.per.eps, "With --prioritized: p_i = |TD error| + eps")->capture_default_str()->check(rdip::above(0));
  app.add_option("--snapshot", c.snapshot_path, "Snapshot file: restored on start when present, written periodically and on SIGTERM; every stored batch is logged beside it (FILE.log.N) and acknowledged once synced");
  app.add_option("--snapshot-every", c.snapshot_every_s, "Seconds between snapshots")->capture_default_str()->check(rdip::positive());
  app.add_option("--log-max-mb", c.log_max_mb, "With --snapshot: a snapshot once the log since the last one holds this many MiB")->capture_default_str()->check(rdip::in_range(1, 1 << 20));
  app.add_option("--stats-every", c.stats_every_s, "Seconds between statistics")->capture_default_str()->check(rdip::positive());
  app.add_option("--seed", c.seed, "Sampling seed")
      ->capture_default_str()
      ->check(rdip::whole_number());
  if (auto exit_status = rdip::parse_command_line(app, argc, argv, "replay_buffer")) return *exit_status;
  for (const char* name : {"--per-alpha", "--per-beta", "--per-beta-updates", "--per-eps"})
    if (!c.per.enabled && app.get_option(name)->count() > 0) {
      std::fprintf(stderr, "replay_buffer: %s takes effect only with --prioritized\n", name);
      return 2;
    }
  if (c.rate.samples_per_insert == 0 && app.get_option("--tolerance")->count() > 0) {
    std::fprintf(stderr, "replay_buffer: --tolerance takes effect only with --samples-per-insert > 0\n");
    return 2;
  }
  if (c.rate.samples_per_insert > 0 && c.rate.tolerance < c.rate.samples_per_insert) {
    std::fprintf(stderr, "replay_buffer: --tolerance (%s) must be at least --samples-per-insert (%s), or inserts and samples can deadlock\n",
                 rdip::format_number(c.rate.tolerance).c_str(), rdip::format_number(c.rate.samples_per_insert).c_str());
    return 2;
  }
  if (!c.snapshot_path.empty()) {  // its folder must exist (a typo would lose every snapshot)
    const auto dir = std::filesystem::path(c.snapshot_path).parent_path();
    if (!dir.empty() && !std::filesystem::is_directory(dir)) {
      std::fprintf(stderr, "replay_buffer: --snapshot: the folder '%s' does not exist\n", dir.string().c_str());
      return 2;
    }
  }
  for (const char* name : {"--snapshot-every", "--log-max-mb"})
    if (c.snapshot_path.empty() && app.get_option(name)->count() > 0) {
      std::fprintf(stderr, "replay_buffer: %s takes effect only with --snapshot\n", name);
      return 2;
    }
  if (auto p = c.validate(); !p.empty()) {
    std::fprintf(stderr, "replay_buffer: config: %s\n", rdip::join_problems(p).c_str());
    return 2;
  }
  if (rdip::Status st = c.bus.check_security(); !st) {  // before anything is written or joined
    std::fprintf(stderr, "replay_buffer: %s\n", st.message().c_str());
    return 2;
  }
  // On the training plane create()'s errors exit 2 (docs/services.md, "Exit codes").
  return rdip::service::create_run_report<ReplayBuffer>(
      "replay_buffer", [&] { return ReplayBuffer::create(c); },
      [&c](const BufferSummary& s) {
        std::printf("replay_buffer: stopped: %llu stored, %llu inserted, %llu rejected (non-finite), %llu rejected (range), "
                    "%llu sampled, %llu snapshots\n",
                    static_cast<unsigned long long>(s.size), static_cast<unsigned long long>(s.inserted),
                    static_cast<unsigned long long>(s.rejected_nonfinite), static_cast<unsigned long long>(s.rejected_range),
                    static_cast<unsigned long long>(s.sampled), static_cast<unsigned long long>(s.snapshots));
        if (c.per.enabled)
          std::printf("replay_buffer: priorities: %llu applied, %llu stale, %llu updates refused\n",
                      static_cast<unsigned long long>(s.priorities_applied),
                      static_cast<unsigned long long>(s.priorities_stale),
                      static_cast<unsigned long long>(s.priority_updates_refused));
        return rdip::service::kDone;
      },
      rdip::service::kBadInput);
}
