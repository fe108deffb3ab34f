// The real-time plane's topics and their QoS profiles, by name, in one place (Cyclone 0.10.2
// has no XML QoS loader; see dds.h). Topic names are "<prefix>/<name>" so that parallel tests
// (and several rigs) never cross-talk. Services include the generated "cyclone/rt.h" through it.
#pragma once

#include <chrono>
#include <string>

#include "cyclone/dds.h"
#include "cyclone/rt.h"

namespace rdip::cyclone {

struct RtTopicNames {
  std::string prefix = "rdip/rt";
  std::string state() const { return prefix + "/state"; }
  std::string command() const { return prefix + "/command"; }
  std::string target() const { return prefix + "/target"; }
  // E-stop presses (any authenticated identity) and releases (operators only): two topics, so
  // that the permissions can tell them apart (docs/security.md).
  std::string estop() const { return prefix + "/estop"; }
  std::string estop_release() const { return prefix + "/estop_release"; }
  std::string lifecycle() const { return prefix + "/lifecycle"; }
  std::string disturbance() const { return prefix + "/disturbance"; }
  std::string stats() const { return prefix + "/bridge_stats"; }
};

namespace qos {
using R = QosSpec::Reliability;
using D = QosSpec::Durability;
// The writers of a real-time loop (State, Command, BridgeStats) never wait on a write: a
// reliable one whose history stays full fails at once (DDS_RETCODE_TIMEOUT), and the loop counts
// it (WriteCounters) instead of blocking up to Cyclone's default 100 ms. max_blocking_time is a
// writer's setting only (no request/offer matching), so readers and other vendors are unaffected.
inline constexpr std::chrono::nanoseconds kNeverBlock{0};
// State at 1 kHz: the newest sample only, best effort (a late sample is worse than none),
// with the offered DEADLINE the bridge promises (1 ms by default).
inline QosSpec state(std::chrono::nanoseconds deadline) {
  return {R::kBestEffort, D::kVolatile, 1, deadline, kNeverBlock};
}
// State for a recorder (rdip record): every sample. Best effort to match the writer; a history
// of 2 s at 1 kHz so that a reader woken late (a loaded machine) still takes all it missed.
inline QosSpec state_all(std::chrono::nanoseconds deadline) {
  return {R::kBestEffort, D::kVolatile, 2000, deadline, kNeverBlock};
}
// Commands: newest only, reliable on loopback, read with the requested deadline; written from the
// controller's loop, so never blocking.
inline QosSpec command(std::optional<std::chrono::nanoseconds> deadline) {
  return {R::kReliable, D::kVolatile, 1, deadline, kNeverBlock};
}
// Targets, E-stop, lifecycle: the latest value matters and late joiners must see it.
inline QosSpec latched() { return {R::kReliable, D::kTransientLocal, 1, std::nullopt}; }
// Disturbances and lifecycle requests are events: none may be lost, none replayed.
inline QosSpec event() { return {R::kReliable, D::kVolatile, 16, std::nullopt}; }
// Loop statistics, about 10 Hz, written from the bridge's loop: never blocking.
inline QosSpec stats() { return {R::kReliable, D::kVolatile, 1, std::nullopt, kNeverBlock}; }
}  // namespace qos

}  // namespace rdip::cyclone
