// What a worker's batches came to (delivery.h), for its summary: no DDS types here.
#pragma once

#include <cstdint>

namespace rdip::sim_worker {

struct DeliveryCounts {
  std::uint64_t batches = 0, transitions = 0;  // sent, each counted once
  std::uint64_t resent = 0;                    // batches sent again
  std::uint64_t buffer_restarts = 0;           // new buffer epochs seen
  std::uint64_t unacked_batches = 0, unacked_transitions = 0;  // never acknowledged: lost
  std::uint64_t acked_transitions = 0;         // of this worker (all its processes), as the buffer last said
  bool durable = false;                        // the acknowledgements meant synced to the buffer's disk
};

}  // namespace rdip::sim_worker
