// services/virtual_rig: the emulated RDIP (rig_sim.h) behind the rig's UDP protocol
// (docs/rig_protocol.md), for the hardware bridge, tests and the scenario runner. Receives
// command packets on bind:port, answers with telemetry at 1 kHz to the bridge it paired with (the
// sender of the first valid command, until it is silent for the command timeout), and takes
// disturbances (impulses, set-state) from the DDS topic "<prefix>/disturbance". The link is
// authenticated with Config::key unless insecure_link. The service skeleton of every service:
// docs/services.md.
// Errors: create() when the socket cannot be bound or a DDS entity cannot be made; run() does not
// fail once created.
// Thread-safety: run() on one thread; stop() from any thread or a signal handler (an atomic flag,
// seen within one cycle).
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/result.h"
#include "rig_protocol/link.h"
#include "rig_protocol/link_key.h"
#include "security/files.h"
#include "rig_sim.h"

namespace rdip::virtual_rig {

struct Config {
  RigOptions rig;
  std::string bind = "127.0.0.1";
  int port = 47110;
  int domain = 60;
  std::string topic_prefix = "rdip/rt";
  std::string rig_name = "rig0";
  bool dds = true;            // subscribe to disturbances
  double latency_ms = 0.0;    // converted to rig.latency_cycles
  double duration = 0.0;      // seconds; 0: until a signal
  bool realtime = false;      // SCHED_FIFO + mlockall
  int cpu = -1;               // pin the loop to this CPU; -1: not pinned
  int hold_cycles = 100;      // a set-state disturbance holds the rig this long before release
  std::string link_key;       // the link's key file (docs/rig_protocol.md, "Key file")
  bool insecure_link = false; // explicitly unauthenticated
  std::optional<rig::LinkKey> key;  // read from link_key by main
  std::optional<security::SecurityFiles> security;  // DDS-Security (docs/security.md); none: without

  std::vector<std::string> validate() const {
    auto p = rig.validate();
    if (port < 1 || port > 65535) p.push_back("port must be 1..65535");
    if (domain < 0 || domain > 232) p.push_back("domain must be 0..232");
    if (!(duration >= 0)) p.push_back("duration must be >= 0");
    if (!(latency_ms >= 0)) p.push_back("latency must be >= 0 ms");
    if (cpu < -1) p.push_back("cpu must be -1 (not pinned) or a CPU number");
    return p;
  }
};

struct Summary {
  rig::LinkCounters link;       // the command packets received and refused
  std::uint64_t overruns = 0;   // cycles that ended after the next deadline
  bool authenticated = false;   // the link had a key
};

class VirtualRig {
 public:
  static Result<std::unique_ptr<VirtualRig>> create(const Config& config);
  ~VirtualRig();
  // Until stop() or Config::duration.
  Result<Summary> run();
  void stop() { stop_.store(true); }

  struct Impl;

 private:
  explicit VirtualRig(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
  std::atomic<bool> stop_{false};
};

}  // namespace rdip::virtual_rig
