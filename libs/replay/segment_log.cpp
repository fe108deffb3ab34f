#include "replay/segment_log.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>

#include "core/binary_io.h"

namespace rdip::replay {

namespace {
namespace fs = std::filesystem;
constexpr std::size_t kHeader = 16;  // u32 size, u32 0, u64 checksum

std::string os_error(const std::string& what, const std::string& path) {
  return what + " '" + path + "': " + std::strerror(errno);
}

// The folder entry of a new segment must be durable before its records count as durable.
void sync_folder(const std::string& file) {
  const std::string dir = fs::path(file).parent_path().string();
  const int dfd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

int create_segment(const std::string& path) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_APPEND | O_CLOEXEC, 0644);
  if (fd >= 0) sync_folder(path);
  return fd;
}
}  // namespace

std::string segment_path(const std::string& base, std::uint64_t n) { return base + ".log." + std::to_string(n); }

std::vector<std::uint64_t> list_segments(const std::string& base) {
  std::vector<std::uint64_t> out;
  const fs::path b(base);
  const fs::path dir = b.parent_path().empty() ? fs::path(".") : b.parent_path();
  const std::string prefix = b.filename().string() + ".log.";
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string digits = name.substr(prefix.size());
    if (digits.size() > 19 || !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
      continue;
    out.push_back(std::stoull(digits));
  }
  std::sort(out.begin(), out.end());
  return out;
}

Result<SegmentRead> read_segment(const std::string& path,
                                 const std::function<Status(const std::uint8_t*, std::size_t)>& each) {
  auto bytes = read_file(path);
  if (!bytes) return Error{bytes.message()};
  const std::vector<std::uint8_t>& b = *bytes;
  SegmentRead r;
  std::size_t at = 0;
  while (b.size() - at >= kHeader) {
    std::uint32_t n = 0, zero = 0;
    std::uint64_t sum = 0;
    std::memcpy(&n, b.data() + at, 4);
    std::memcpy(&zero, b.data() + at + 4, 4);
    std::memcpy(&sum, b.data() + at + 8, 8);
    if (zero != 0 || n > SegmentLog::kMaxRecordBytes || b.size() - at - kHeader < n) break;
    const std::uint8_t* payload = b.data() + at + kHeader;
    if (fnv1a(payload, n) != sum) break;
    if (auto s = each(payload, n); !s) return Error{path + ": record " + std::to_string(r.records) + ": " + s.message()};
    ++r.records;
    at += kHeader + n;
  }
  r.bytes = at;
  r.torn_bytes = b.size() - at;
  return r;
}

Result<std::unique_ptr<SegmentLog>> SegmentLog::open(const std::string& base, std::uint64_t first,
                                                      std::function<void()> writer_took) {
  const std::string path = segment_path(base, first);
  const int fd = create_segment(path);
  if (fd < 0) return Error{os_error("cannot create the log segment", path)};
  return std::unique_ptr<SegmentLog>(new SegmentLog(base, first, fd, std::move(writer_took)));
}

SegmentLog::SegmentLog(std::string base, std::uint64_t first, int fd, std::function<void()> writer_took)
    : base_(std::move(base)), writer_took_(std::move(writer_took)), segment_(first), fd_(fd) {
  segment_bytes_[first] = 0;
  writer_ = std::thread([this] { writer_loop(); });
}

SegmentLog::~SegmentLog() {
  {
    std::lock_guard<std::mutex> l(mu_);
    stopping_ = true;
  }
  wake_.notify_all();
  writer_.join();
  ::close(fd_);
}

std::uint64_t SegmentLog::append(const std::uint8_t* payload, std::size_t n) {
  return append(n, [&](std::uint8_t* out) { std::memcpy(out, payload, n); });
}

std::uint64_t SegmentLog::append(std::size_t n, const std::function<void(std::uint8_t*)>& fill) {
  std::uint64_t ticket;
  {
    std::lock_guard<std::mutex> l(mu_);
    const std::size_t at = pending_.size();
    pending_.resize(at + kHeader + n);
    std::uint8_t* h = pending_.data() + at;
    const std::uint32_t size = static_cast<std::uint32_t>(n), zero = 0;
    fill(h + kHeader);
    const std::uint64_t sum = fnv1a(h + kHeader, n);
    std::memcpy(h, &size, 4);
    std::memcpy(h + 4, &zero, 4);
    std::memcpy(h + 8, &sum, 8);
    ticket = ++appended_;
  }
  segment_bytes_[segment_] += kHeader + n;
  wake_.notify_one();
  return ticket;
}

std::uint64_t SegmentLog::durable() const {
  std::lock_guard<std::mutex> l(mu_);
  return durable_;
}

Status SegmentLog::error() const {
  std::lock_guard<std::mutex> l(mu_);
  return error_.empty() ? Status::Ok() : Status(Error{error_});
}

std::uint64_t SegmentLog::bytes() const {
  std::uint64_t b = 0;
  for (const auto& [n, size] : segment_bytes_) b += size;
  return b;
}

void SegmentLog::write_out(std::vector<std::uint8_t>& buf, std::uint64_t ticket) {
  std::string err;
  std::size_t done = 0;
  while (done < buf.size()) {
    const ssize_t w = ::write(fd_, buf.data() + done, buf.size() - done);
    if (w < 0 && errno == EINTR) continue;
    if (w < 0) {
      err = os_error("cannot write the log segment", segment_path(base_, segment_));
      break;
    }
    done += static_cast<std::size_t>(w);
  }
  if (err.empty() && !buf.empty() && ::fdatasync(fd_) != 0)
    err = os_error("cannot sync the log segment", segment_path(base_, segment_));
  buf.clear();
  std::lock_guard<std::mutex> l(mu_);
  if (!err.empty() && error_.empty()) error_ = err;
  if (error_.empty()) durable_ = std::max(durable_, ticket);
}

void SegmentLog::writer_loop() {
  std::vector<std::uint8_t> buf;
  for (;;) {
    std::uint64_t ticket = 0;
    bool last = false;
    {
      std::unique_lock<std::mutex> l(mu_);
      wake_.wait(l, [&] { return stopping_ || !pending_.empty(); });
    }
    {
      // The segment first, then what is pending (rotate()'s order): records taken here are
      // written before a rotate() can start the next segment, never into it (a record stored
      // before a snapshot and logged after its rotation would be restored twice).
      std::lock_guard<std::mutex> io(io_);
      {
        std::lock_guard<std::mutex> l(mu_);
        buf.swap(pending_);
        ticket = appended_;
        last = stopping_;
      }
      if (writer_took_) writer_took_();
      write_out(buf, ticket);
    }
    if (last) {
      std::lock_guard<std::mutex> l(mu_);
      if (pending_.empty()) return;
    }
  }
}

Result<std::uint64_t> SegmentLog::rotate() {
  std::lock_guard<std::mutex> io(io_);
  std::vector<std::uint8_t> buf;
  std::uint64_t ticket;
  {
    std::lock_guard<std::mutex> l(mu_);
    buf.swap(pending_);
    ticket = appended_;
  }
  write_out(buf, ticket);
  if (auto s = error(); !s) return Error{s.message()};
  const std::string next = segment_path(base_, segment_ + 1);
  const int fd = create_segment(next);
  if (fd < 0) return Error{os_error("cannot create the log segment", next)};
  ::close(fd_);
  fd_ = fd;
  segment_bytes_[++segment_] = 0;
  return segment_;
}

void SegmentLog::remove_before(std::uint64_t n) {
  for (std::uint64_t s : list_segments(base_))
    if (s < n) ::unlink(segment_path(base_, s).c_str());
  segment_bytes_.erase(segment_bytes_.begin(), segment_bytes_.lower_bound(n));
}

}  // namespace rdip::replay
