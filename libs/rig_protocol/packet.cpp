#include "rig_protocol/packet.h"

#include <bit>
#include <cmath>
#include <cstring>

namespace rdip::rig {

namespace {

static_assert(std::endian::native == std::endian::little, "the wire format is little-endian");

class Writer {
 public:
  explicit Writer(Buffer& b) : b_(b) {}
  template <class T>
  void put(T v) {
    std::memcpy(b_.data() + n_, &v, sizeof v);
    n_ += sizeof v;
  }
  std::size_t size() const { return n_; }
  void finish() { put(crc32({b_.data(), n_})); }

 private:
  Buffer& b_;
  std::size_t n_ = 0;
};

class Reader {
 public:
  explicit Reader(std::span<const std::uint8_t> b) : b_(b) {}
  template <class T>
  T get() {
    T v;
    std::memcpy(&v, b_.data() + n_, sizeof v);
    n_ += sizeof v;
    return v;
  }

 private:
  std::span<const std::uint8_t> b_;
  std::size_t n_ = 0;
};

void put_header(Writer& w, PacketType type, std::uint32_t seq, std::int64_t stamp_ns) {
  w.put(kMagic);
  w.put(kVersion);
  w.put(static_cast<std::uint8_t>(type));
  w.put(seq);
  w.put(stamp_ns);
}

// Checks size, magic, version, type and CRC; leaves `r` after the header.
DecodeError check_frame(std::span<const std::uint8_t> bytes, PacketType type, std::size_t size,
                        Reader& r, std::uint32_t& seq, std::int64_t& stamp_ns) {
  if (bytes.size() < kHeaderSize) return DecodeError::kWrongSize;
  if (r.get<std::uint16_t>() != kMagic) return DecodeError::kBadMagic;
  if (r.get<std::uint8_t>() != kVersion) return DecodeError::kBadVersion;
  if (r.get<std::uint8_t>() != static_cast<std::uint8_t>(type)) return DecodeError::kWrongType;
  if (bytes.size() != size) return DecodeError::kWrongSize;
  std::uint32_t crc;
  std::memcpy(&crc, bytes.data() + size - 4, 4);
  if (crc != crc32(bytes.first(size - 4))) return DecodeError::kBadChecksum;
  seq = r.get<std::uint32_t>();
  stamp_ns = r.get<std::int64_t>();
  return DecodeError::kNone;
}

}  // namespace

std::uint32_t crc32(std::span<const std::uint8_t> bytes) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (std::uint8_t b : bytes) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return ~c;
}

std::size_t encode(const CommandPacket& p, Buffer& out) {
  Writer w(out);
  put_header(w, PacketType::kCommand, p.seq, p.stamp_ns);
  w.put(static_cast<std::uint8_t>(p.mode));
  w.put(p.flags);
  w.put(std::uint16_t{0});  // reserved
  w.put(p.value);
  w.put(p.ack_seq);
  w.finish();
  return w.size();
}

std::size_t encode(const TelemetryPacket& p, Buffer& out) {
  Writer w(out);
  put_header(w, PacketType::kTelemetry, p.seq, p.stamp_ns);
  w.put(p.counts_theta);
  w.put(p.counts_alpha);
  w.put(p.counts_beta);
  w.put(p.command_seq);
  w.put(p.status);
  w.put(std::uint16_t{0});  // reserved
  w.put(p.applied);
  w.finish();
  return w.size();
}

DecodeError decode(std::span<const std::uint8_t> bytes, CommandPacket& out) {
  Reader r(bytes);
  CommandPacket p;
  if (auto e = check_frame(bytes, PacketType::kCommand, kCommandSize, r, p.seq, p.stamp_ns);
      e != DecodeError::kNone)
    return e;
  const auto mode = r.get<std::uint8_t>();
  p.flags = r.get<std::uint8_t>();
  r.get<std::uint16_t>();
  p.value = r.get<float>();
  p.ack_seq = r.get<std::uint32_t>();
  if (mode > 1 || !std::isfinite(p.value)) return DecodeError::kBadValue;
  p.mode = static_cast<CommandMode>(mode);
  out = p;
  return DecodeError::kNone;
}

DecodeError decode(std::span<const std::uint8_t> bytes, TelemetryPacket& out) {
  Reader r(bytes);
  TelemetryPacket p;
  if (auto e = check_frame(bytes, PacketType::kTelemetry, kTelemetrySize, r, p.seq, p.stamp_ns);
      e != DecodeError::kNone)
    return e;
  p.counts_theta = r.get<std::int32_t>();
  p.counts_alpha = r.get<std::int32_t>();
  p.counts_beta = r.get<std::int32_t>();
  p.command_seq = r.get<std::uint32_t>();
  p.status = r.get<std::uint16_t>();
  r.get<std::uint16_t>();
  p.applied = r.get<float>();
  if (!std::isfinite(p.applied)) return DecodeError::kBadValue;
  out = p;
  return DecodeError::kNone;
}

std::string_view to_string(DecodeError e) {
  switch (e) {
    case DecodeError::kNone: return "ok";
    case DecodeError::kWrongSize: return "wrong packet size";
    case DecodeError::kBadMagic: return "bad magic (expected 0x5244)";
    case DecodeError::kBadVersion: return "unsupported protocol version (expected 1)";
    case DecodeError::kWrongType: return "unexpected packet type";
    case DecodeError::kBadChecksum: return "CRC-32 mismatch";
    case DecodeError::kBadValue: return "field out of range";
  }
  return "?";
}

SequenceTracker::Verdict SequenceTracker::accept(std::uint32_t seq) {
  if (!started_) {
    started_ = true;
    newest_ = seq;
    return Verdict::kFirst;
  }
  const auto diff = static_cast<std::int32_t>(seq - newest_);  // RFC 1982 serial arithmetic
  if (diff == 0) {
    ++duplicates_;
    return Verdict::kDuplicate;
  }
  if (diff < 0) {
    ++out_of_order_;
    return Verdict::kOutOfOrder;
  }
  newest_ = seq;
  if (diff == 1) return Verdict::kNext;
  lost_ += static_cast<std::uint64_t>(diff - 1);
  return Verdict::kGap;
}

}  // namespace rdip::rig
