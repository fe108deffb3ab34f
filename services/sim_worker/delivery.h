// How a worker's transitions reach the buffer and stay there (issue 27). Every TransitionBatch
// is numbered (seq 0, 1, ... under this process's epoch) and kept until the buffer acknowledges
// it (idl::InsertAck: the buffer has it durable, in its synced log or its snapshot). A batch not
// acknowledged is sent again, in order, when the buffer restarts (a new buffer_epoch) or after
// resend_after_s without an acknowledgement; the buffer stores each batch once. At most
// max_unacked batches wait for their acknowledgement: past that the worker waits (a buffer that
// cannot sync holds the workers back instead of losing what they sent). What was still not
// acknowledged when the worker stopped is counted and said (lost).
// Not thread-safe: the worker's run thread owns it.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <functional>
#include <string>

#include "bus/bus.h"
#include "delivery_counts.h"
#include "fastdds/train.h"

namespace rdip::sim_worker {

struct DeliveryOptions {
  int max_unacked = 128;        // batches (the transitions writer keeps 256)
  double resend_after_s = 3.0;  // without an acknowledgement of the oldest batch
};

class Delivery {
 public:
  Delivery(std::string worker, std::uint64_t epoch, DeliveryOptions options, bus::Writer<idl::TransitionBatch> writer,
           bus::Reader<idl::InsertAck> acks);

  // Sends `b` as the next batch (sets its seq and epoch) and keeps a copy. While the window is
  // full, or a write is refused, calls `idle` and retries until `stop`.
  void send(idl::TransitionBatch& b, const std::function<void()>& idle, const std::atomic<bool>& stop);
  // The buffer holds inserts back (its rate limiter): no acknowledgement is due meanwhile.
  void hold();
  // Takes in acknowledgements; sends again what a restarted or silent buffer lacks.
  void poll(const std::function<void()>& idle, const std::atomic<bool>& stop);
  // Until every batch is acknowledged or `limit_s` has passed; true when all were.
  bool drain(double limit_s, const std::function<void()>& idle);
  std::uint64_t next_seq() const { return seq_; }
  std::size_t matched() const { return writer_.matched(); }
  DeliveryCounts counts() const;

 private:
  void resend_all(const std::function<void()>& idle, const std::atomic<bool>& stop);
  bool write(idl::TransitionBatch& b, const std::function<void()>& idle, const std::atomic<bool>& stop);

  using clock = std::chrono::steady_clock;
  std::string worker_;
  std::uint64_t epoch_;
  DeliveryOptions opt_;
  bus::Writer<idl::TransitionBatch> writer_;
  bus::Reader<idl::InsertAck> acks_;
  std::deque<idl::TransitionBatch> unacked_;
  clock::time_point last_progress_ = clock::now();  // of the oldest unacknowledged batch
  std::uint64_t seq_ = 0, buffer_epoch_ = 0;
  bool resending_ = false;
  clock::time_point write_deadline_ = clock::time_point::max();  // drain()'s
  DeliveryCounts counts_;
};

}  // namespace rdip::sim_worker
