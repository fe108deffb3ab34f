// services/hardware_bridge: the only process that talks to the rig. Every period (1 ms): read the
// rig's telemetry (UDP, docs/rig_protocol.md) -> publish State (DEADLINE QoS) -> apply the newest
// Command through the safety governor (safety.h) -> write the command packet; on absolute
// deadlines, SCHED_FIFO + mlockall when permitted (Config::realtime), pinned to Config::cpu when
// given. Loop statistics go to "<prefix>/bridge_stats" every stats_every loops; run() returns
// the last of them with the rest of the summary, written at exit as one JSON line
// (summary_json). Every DDS write of the loop is timed and its result counted, never waited out
// (docs/realtime.md, "Writes never block the loop"). The service skeleton: docs/services.md.
// Errors: create() when the socket, the rig's address or a DDS entity cannot be made (the
// configuration is checked before: Config::validate()); run() does not fail once created.
// Thread-safety: run() on one thread; stop() from any thread or a signal handler (an atomic flag,
// seen within one period).
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>

#include "core/json_write.h"
#include "core/result.h"
#include "cyclone/rt.h"
#include "config.h"

namespace rdip::bridge {

struct Summary {
  rdip_rt_BridgeStats stats{};  // the loop's counters and histograms, as published
  std::uint64_t latency_samples = 0, link_losses = 0, rig_faults = 0;
  // State stamp -> the controller's Command stamp (DDS delivery + its computation) [ns].
  std::int64_t controller_p50_ns = 0, controller_p99_ns = 0, controller_max_ns = 0;
  double last_trip_dtheta = 0;  // [rad/s]
  std::string lifecycle;        // the governor's state at exit
  estimation::ObserverCounts observer;  // the rate observer's modes (zero with another estimate)
};

// The exit line's members (microseconds to 0.1 us), in the order they have always had.
Json summary_json(const Summary& s);

class HardwareBridge {
 public:
  static Result<std::unique_ptr<HardwareBridge>> create(const Config& config);
  ~HardwareBridge();
  // Until stop() or Config::duration.
  Result<Summary> run();
  void stop() { stop_.store(true); }

  struct Impl;

 private:
  explicit HardwareBridge(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
  std::atomic<bool> stop_{false};
};

}  // namespace rdip::bridge
