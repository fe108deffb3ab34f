#include "delivery.h"

#include <thread>

namespace rdip::sim_worker {

namespace {
double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}
}  // namespace

Delivery::Delivery(std::string worker, std::uint64_t epoch, DeliveryOptions options,
                   bus::Writer<idl::TransitionBatch> writer, bus::Reader<idl::InsertAck> acks)
    : worker_(std::move(worker)), epoch_(epoch), opt_(options), writer_(std::move(writer)), acks_(std::move(acks)) {}

bool Delivery::write(idl::TransitionBatch& b, const std::function<void()>& idle, const std::atomic<bool>& stop) {
  // A full reliable history blocks each write at most the profile's max_blocking_time.
  while (!writer_.write(b)) {
    if (stop.load() || clock::now() > write_deadline_) return false;
    idle();
  }
  return true;
}

void Delivery::send(idl::TransitionBatch& b, const std::function<void()>& idle, const std::atomic<bool>& stop) {
  while (unacked_.size() >= static_cast<std::size_t>(opt_.max_unacked) && !stop.load()) {
    idle();
    poll(idle, stop);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  b.seq(seq_++);
  b.epoch(epoch_);
  (void)write(b, idle, stop);  // kept even when refused: it is sent again until acknowledged
  if (unacked_.empty()) last_progress_ = clock::now();
  unacked_.push_back(b);
  ++counts_.batches;
  counts_.transitions += b.reward().size();
}

void Delivery::hold() { last_progress_ = clock::now(); }

void Delivery::poll(const std::function<void()>& idle, const std::atomic<bool>& stop) {
  if (resending_) return;  // called back from a write of resend_all()
  bool restarted = false;
  for (idl::InsertAck a; acks_.take(a);) {
    if (a.worker() != worker_) continue;
    if (a.buffer_epoch() != buffer_epoch_) {
      if (buffer_epoch_ != 0) restarted = true, ++counts_.buffer_restarts;
      buffer_epoch_ = a.buffer_epoch();
    }
    counts_.durable = a.durable();
    if (a.worker_epoch() != epoch_) continue;  // of an earlier process of this worker
    counts_.acked_transitions = a.transitions();
    bool progressed = false;
    while (!unacked_.empty() && unacked_.front().seq() < a.batches()) unacked_.pop_front(), progressed = true;
    if (progressed) last_progress_ = clock::now();
  }
  if (unacked_.empty()) return;
  if (restarted || (seconds_since(last_progress_) > opt_.resend_after_s && writer_.matched() > 0)) resend_all(idle, stop);
}

void Delivery::resend_all(const std::function<void()>& idle, const std::atomic<bool>& stop) {
  resending_ = true;
  for (auto& b : unacked_) {
    if (!write(b, idle, stop)) break;
    ++counts_.resent;
  }
  resending_ = false;
  last_progress_ = clock::now();
}

bool Delivery::drain(double limit_s, const std::function<void()>& idle) {
  const std::atomic<bool> never{false};
  write_deadline_ = clock::now() + std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(limit_s));
  while (!unacked_.empty() && clock::now() < write_deadline_) {
    idle();
    poll(idle, never);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  write_deadline_ = clock::time_point::max();
  return unacked_.empty();
}

DeliveryCounts Delivery::counts() const {
  DeliveryCounts c = counts_;
  c.unacked_batches = unacked_.size();
  c.unacked_transitions = 0;
  for (const auto& b : unacked_) c.unacked_transitions += b.reward().size();
  return c;
}

}  // namespace rdip::sim_worker
