// Little-endian binary records for checkpoints, policy files and snapshots, and the atomic file
// write they all use (temp file in the same folder, fsync, rename: a reader never sees a half
// file, and a failed write leaves the previous file untouched).
// The writer appends to memory; the reader checks every read against the bytes left, so a
// truncated or corrupt file is an error value, never a crash.
#pragma once

#include <bit>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "core/result.h"

namespace rdip {

static_assert(std::endian::native == std::endian::little, "rdip's binary files are little-endian");

// FNV-1a, 64 bit, of n bytes, continuing from h: guards against truncation, bit rot and a changed
// file, not against tampering.
inline constexpr std::uint64_t kFnv1aStart = 0xcbf29ce484222325ULL;
inline std::uint64_t fnv1a(const void* data, std::size_t n, std::uint64_t h = kFnv1aStart) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 0x100000001b3ULL;
  return h;
}

class BinaryWriter {
 public:
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const std::size_t at = bytes_.size();
    bytes_.resize(at + sizeof(T));
    std::memcpy(bytes_.data() + at, &v, sizeof(T));
  }
  template <class T>
  void put_array(const T* data, std::size_t n) {
    static_assert(std::is_trivially_copyable_v<T>);
    put<std::uint64_t>(n);
    const auto* p = reinterpret_cast<const std::uint8_t*>(data);
    bytes_.insert(bytes_.end(), p, p + n * sizeof(T));
  }
  template <class T>
  void put_vector(const std::vector<T>& v) { put_array(v.data(), v.size()); }
  void put_string(const std::string& s) { put_array(s.data(), s.size()); }

  const std::vector<std::uint8_t>& bytes() const { return bytes_; }

 private:
  std::vector<std::uint8_t> bytes_;
};

class BinaryReader {
 public:
  explicit BinaryReader(std::vector<std::uint8_t> bytes, std::string source = "<memory>")
      : bytes_(std::move(bytes)), source_(std::move(source)) {}

  template <class T>
  Status get(T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    if (left() < sizeof(T)) return truncated();
    std::memcpy(&v, bytes_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return Status::Ok();
  }
  // Reads an array whose stored length must equal `n` (the caller knows the shape).
  template <class T>
  Status get_array(T* data, std::size_t n) {
    std::uint64_t stored = 0;
    if (auto s = get(stored); !s) return s;
    if (stored != n)
      return Error{source_ + ": array of " + std::to_string(stored) + " elements where " +
                   std::to_string(n) + " were expected"};
    if (left() < n * sizeof(T)) return truncated();
    std::memcpy(data, bytes_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
    return Status::Ok();
  }
  // Reads an array of any stored length up to `max_n`.
  template <class T>
  Status get_vector(std::vector<T>& v, std::size_t max_n) {
    std::uint64_t stored = 0;
    if (auto s = get(stored); !s) return s;
    if (stored > max_n || left() < stored * sizeof(T)) return truncated();
    v.resize(stored);
    std::memcpy(v.data(), bytes_.data() + pos_, stored * sizeof(T));
    pos_ += stored * sizeof(T);
    return Status::Ok();
  }
  Status get_string(std::string& s, std::size_t max_n = 4096) {
    std::vector<char> v;
    if (auto st = get_vector(v, max_n); !st) return st;
    s.assign(v.begin(), v.end());
    return Status::Ok();
  }

  std::size_t left() const { return bytes_.size() - pos_; }
  const std::string& source() const { return source_; }

 private:
  Status truncated() const { return Error{source_ + ": truncated or corrupt (at byte " + std::to_string(pos_) + ")"}; }
  std::vector<std::uint8_t> bytes_;
  std::size_t pos_ = 0;
  std::string source_;
};

// Writes `bytes` to `path` atomically (path.tmp.<pid>, fsync, rename, fsync of the folder).
Status write_file_atomically(const std::string& path, const std::vector<std::uint8_t>& bytes);
// The same for text (a CSV, a JSON report, an option list).
inline Status write_text_atomically(const std::string& path, const std::string& text) {
  return write_file_atomically(path, std::vector<std::uint8_t>(text.begin(), text.end()));
}
// An error naming `path` and the reason when no file can be made beside it (its folder is
// missing or read-only): for a long run to check before it starts, not at its end. Makes and
// removes a probe file; `path` itself is not touched.
Status can_write_beside(const std::string& path);
Result<std::vector<std::uint8_t>> read_file(const std::string& path);

// A resumable optimiser's whole state (anything with Status save(std::ostream&): es::Es,
// apg::Shac) written atomically, so that a crash keeps the last one.
template <class Optimiser>
Status save_state_atomically(const Optimiser& opt, const std::string& path) {
  std::ostringstream state;
  if (Status s = opt.save(state); !s) return s;
  return write_text_atomically(path, state.str());
}
// On a resume: a curve file (CSV, rows beginning with an iteration number) cut back to the rows up
// to `iteration`, since a run stopped between state saves wrote rows past it. The header (the
// first row) and rows that do not begin with a number stay; blank rows go.
Status cut_curve(const std::string& path, long long iteration);

}  // namespace rdip
