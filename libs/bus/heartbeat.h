// The liveness beat every training-plane service sends on rdip/health (idl/health.idl).
#pragma once

#include <cstdint>
#include <string>

#include "fastdds/health.h"

namespace rdip::bus {

// The next beat of `process` (its key) in `role`: `count` is the service's running count,
// incremented here; `stopping` marks the beats sent while it shuts down.
inline idl::Heartbeat next_heartbeat(const std::string& process, const char* role,
                                     std::uint64_t& count, std::int64_t stamp_ns, bool stopping) {
  idl::Heartbeat h;
  h.process(process);
  h.role(role);
  h.count(++count);
  h.stamp_ns(stamp_ns);
  h.state(stopping ? idl::PROCESS_STOPPING : idl::PROCESS_RUNNING);
  return h;
}

}  // namespace rdip::bus
