// An append-only log of records in numbered segment files beside a snapshot (issue 27): what the
// replay buffer has accepted since its last snapshot, so that a restart restores snapshot + log.
// Segment n is the file `<base>.log.<n>`; a record is framed as
//   u32 payload bytes | u32 0 | u64 FNV-1a of the payload | payload
// so that a torn tail (a kill during a write) is recognised and dropped on reading.
// Group commit: append() copies the payload into memory and returns its ticket (1, 2, ...); a
// background thread writes what has been appended and fdatasyncs it, then advances durable():
// every record of a ticket <= durable() is on disk and survives a SIGKILL or a power cut.
// rotate() ends the current segment (written and synced) and starts the next: the owner then
// writes a snapshot that covers everything before it and removes the older segments.
// Thread-safety: append(), rotate(), remove_before(), bytes() from one owner thread; durable()
// and error() from any thread. The destructor writes and syncs what was appended, then joins.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "core/result.h"

namespace rdip::replay {

// The segment numbers present for `base`, ascending (files `<base>.log.<n>`).
std::vector<std::uint64_t> list_segments(const std::string& base);
std::string segment_path(const std::string& base, std::uint64_t n);

struct SegmentRead {
  std::uint64_t records = 0;
  std::uint64_t bytes = 0;       // of whole records read
  std::uint64_t torn_bytes = 0;  // after the last whole record: a tail never synced, dropped
};
// Calls `each` with every whole record's payload of one segment, in order; stops at the first
// torn or corrupt frame (counted in torn_bytes). An error from `each` ends the read with it.
Result<SegmentRead> read_segment(const std::string& path,
                                 const std::function<Status(const std::uint8_t*, std::size_t)>& each);

class SegmentLog {
 public:
  static constexpr std::uint32_t kMaxRecordBytes = 64u << 20;
  // Starts writing segment `first` (created empty, or truncated when it exists). `writer_took`
  // (tests): called by the writer thread each time it has taken the pending records, before it
  // writes them.
  static Result<std::unique_ptr<SegmentLog>> open(const std::string& base, std::uint64_t first,
                                                  std::function<void()> writer_took = {});
  ~SegmentLog();
  SegmentLog(const SegmentLog&) = delete;
  SegmentLog& operator=(const SegmentLog&) = delete;

  // Appends one record (at most kMaxRecordBytes); returns its ticket. The record is durable once
  // durable() >= its ticket.
  std::uint64_t append(const std::uint8_t* payload, std::size_t n);
  // Appends a record whose payload `fill` writes into the n bytes it is given (no extra copy).
  std::uint64_t append(std::size_t n, const std::function<void(std::uint8_t*)>& fill);
  std::uint64_t durable() const;
  // A write or sync failure, sticky: durable() stops advancing from then on.
  Status error() const;
  // Syncs everything appended into the current segment and starts the next; returns its number.
  Result<std::uint64_t> rotate();
  // Deletes the segments numbered below `n` (those a snapshot covers).
  void remove_before(std::uint64_t n);
  std::uint64_t segment() const { return segment_; }
  // Bytes appended to the segments not yet removed (the log's disk use).
  std::uint64_t bytes() const;

 private:
  SegmentLog(std::string base, std::uint64_t first, int fd, std::function<void()> writer_took);
  void writer_loop();
  // Writes and syncs `buf` (records up to `ticket`); call with io_ held.
  void write_out(std::vector<std::uint8_t>& buf, std::uint64_t ticket);

  std::string base_;
  std::function<void()> writer_took_;
  std::uint64_t segment_;
  int fd_;
  std::map<std::uint64_t, std::uint64_t> segment_bytes_;  // appended per live segment (owner thread)

  mutable std::mutex mu_;  // guards the fields below
  std::condition_variable wake_;
  std::vector<std::uint8_t> pending_;
  std::uint64_t appended_ = 0, durable_ = 0;
  bool stopping_ = false;
  std::string error_;

  std::mutex io_;  // held while a buffer is written and synced, and across a rotation
  std::thread writer_;
};

}  // namespace rdip::replay
