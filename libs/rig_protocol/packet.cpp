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
  // The CRC of everything so far, then (version 2) the tag of everything before it.
  void finish(const HmacSha256* key) {
    put(crc32({b_.data(), n_}));
    if (!key) return;
    const Tag t = key->tag({b_.data(), n_});
    std::memcpy(b_.data() + n_, t.data(), t.size());
    n_ += t.size();
  }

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

void put_header(Writer& w, PacketType type, std::uint32_t seq, std::int64_t stamp_ns, const HmacSha256* key) {
  w.put(kMagic);
  w.put(key ? kVersionAuthenticated : kVersion);
  w.put(static_cast<std::uint8_t>(type));
  w.put(seq);
  w.put(stamp_ns);
}

// Checks size, magic, version, type, CRC and (with a key) the tag, in docs/rig_protocol.md's
// order; leaves `r` after the header. `size` is the plain (version 1) size.
DecodeError check_frame(std::span<const std::uint8_t> bytes, PacketType type, std::size_t size,
                        const HmacSha256* key, Reader& r, std::uint32_t& seq, std::int64_t& stamp_ns) {
  if (bytes.size() < kHeaderSize) return DecodeError::kWrongSize;
  if (r.get<std::uint16_t>() != kMagic) return DecodeError::kBadMagic;
  const auto version = r.get<std::uint8_t>();
  if (version != kVersion && version != kVersionAuthenticated) return DecodeError::kBadVersion;
  if (r.get<std::uint8_t>() != static_cast<std::uint8_t>(type)) return DecodeError::kWrongType;
  const bool tagged = version == kVersionAuthenticated;
  if (bytes.size() != size + (tagged ? kTagSize : 0)) return DecodeError::kWrongSize;
  std::uint32_t crc;
  std::memcpy(&crc, bytes.data() + size - 4, 4);
  if (crc != crc32(bytes.first(size - 4))) return DecodeError::kBadChecksum;
  if (key && !tagged) return DecodeError::kBadTag;
  if (!key && tagged) return DecodeError::kUnexpectedTag;
  if (key && !key->verify(bytes.first(size), bytes.subspan(size).first<kTagSize>())) return DecodeError::kBadTag;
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

std::size_t encode(const CommandPacket& p, Buffer& out, const HmacSha256* key) {
  Writer w(out);
  put_header(w, PacketType::kCommand, p.seq, p.stamp_ns, key);
  w.put(static_cast<std::uint8_t>(p.mode));
  w.put(p.flags);
  w.put(std::uint16_t{0});  // reserved
  w.put(p.value);
  w.put(p.ack_seq);
  w.finish(key);
  return w.size();
}

std::size_t encode(const TelemetryPacket& p, Buffer& out, const HmacSha256* key) {
  Writer w(out);
  put_header(w, PacketType::kTelemetry, p.seq, p.stamp_ns, key);
  w.put(p.counts_theta);
  w.put(p.counts_alpha);
  w.put(p.counts_beta);
  w.put(p.command_seq);
  w.put(p.status);
  w.put(std::uint16_t{0});  // reserved
  w.put(p.applied);
  w.finish(key);
  return w.size();
}

DecodeError decode(std::span<const std::uint8_t> bytes, CommandPacket& out, const HmacSha256* key) {
  Reader r(bytes);
  CommandPacket p;
  if (auto e = check_frame(bytes, PacketType::kCommand, kCommandSize, key, r, p.seq, p.stamp_ns);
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

DecodeError decode(std::span<const std::uint8_t> bytes, TelemetryPacket& out, const HmacSha256* key) {
  Reader r(bytes);
  TelemetryPacket p;
  if (auto e = check_frame(bytes, PacketType::kTelemetry, kTelemetrySize, key, r, p.seq, p.stamp_ns);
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
    case DecodeError::kBadVersion: return "unsupported protocol version (expected 1 or 2)";
    case DecodeError::kWrongType: return "unexpected packet type";
    case DecodeError::kBadChecksum: return "CRC-32 mismatch";
    case DecodeError::kBadTag: return "authentication tag missing or wrong";
    case DecodeError::kUnexpectedTag: return "authenticated packet on an insecure link";
    case DecodeError::kBadValue: return "field out of range";
  }
  return "?";
}

SequenceTracker::Verdict SequenceTracker::accept(std::uint32_t seq, std::int64_t stamp_ns) {
  if (!started_) {
    if (floor_ && stamp_ns <= newest_stamp_) {  // older than what the last peer sent
      ++out_of_order_;
      return Verdict::kJump;
    }
    started_ = true, candidate_ = false;
    newest_ = seq, newest_stamp_ = stamp_ns;
    return Verdict::kFirst;
  }
  const auto diff = static_cast<std::int32_t>(seq - newest_);  // RFC 1982 serial arithmetic
  const auto window = static_cast<std::int32_t>(kWindow);
  if (diff >= 1 && diff <= window) {
    newest_ = seq, newest_stamp_ = stamp_ns, candidate_ = false;
    if (diff == 1) return Verdict::kNext;
    lost_ += static_cast<std::uint64_t>(diff - 1);
    return Verdict::kGap;
  }
  if (diff == 0) {
    ++duplicates_;
    return Verdict::kDuplicate;
  }
  if (diff < 0 && diff >= -window) {
    ++out_of_order_;
    return Verdict::kOutOfOrder;
  }
  // Beyond the window: trusted only when the next packet continues it, both newer in time.
  const std::uint32_t after_candidate = seq - candidate_seq_;
  if (candidate_ && after_candidate >= 1 && after_candidate <= kWindow && candidate_stamp_ > newest_stamp_ &&
      stamp_ns > candidate_stamp_) {
    newest_ = seq, newest_stamp_ = stamp_ns, candidate_ = false;
    ++resyncs_;
    return Verdict::kResync;
  }
  candidate_ = true, candidate_seq_ = seq, candidate_stamp_ = stamp_ns;
  ++(diff < 0 ? out_of_order_ : jumps_);  // far behind (a replay, a restarted peer) or ahead
  return Verdict::kJump;
}

void SequenceTracker::reset(bool keep_stamp_floor) {
  floor_ = keep_stamp_floor && (started_ || floor_);
  started_ = false, candidate_ = false;
}

}  // namespace rdip::rig
