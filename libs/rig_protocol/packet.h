// The rig's UDP protocol (docs/rig_protocol.md): two fixed-size little-endian packets, a command
// from the bridge to the rig and telemetry from the rig to the bridge, each with a sequence
// number and a CRC-32, and on an authenticated link (version 2) an HMAC-SHA256 tag after the CRC.
// encode never fails; decode validates everything and says why a packet is refused.
// SequenceTracker classifies arriving sequence numbers (new, lost in between, duplicate, out of
// order, or a jump beyond the window that is not trusted). Plain functions and values:
// thread-compatible, no allocation.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include "rig_protocol/hmac.h"

namespace rdip::rig {

inline constexpr std::uint16_t kMagic = 0x5244;  // bytes 0x44 0x52 on the wire (little-endian)
inline constexpr std::uint8_t kVersion = 1;               // plain: an insecure link
inline constexpr std::uint8_t kVersionAuthenticated = 2;  // the same packet + an HMAC-SHA256 tag

enum class PacketType : std::uint8_t { kCommand = 1, kTelemetry = 2 };

// Header (16 bytes) + payload + CRC-32 (4 bytes) [+ tag (32 bytes), version 2].
inline constexpr std::size_t kHeaderSize = 16;
inline constexpr std::size_t kCommandSize = 32;
inline constexpr std::size_t kTelemetrySize = 44;
inline constexpr std::size_t kMaxPacketSize = 128;

// What the command's value means.
enum class CommandMode : std::uint8_t {
  kAcceleration = 0,  // value = arm acceleration theta'' [rad/s^2] (the paper's u)
  kVelocity = 1,      // value = arm velocity set-point [rad/s]
};

// Command flags.
inline constexpr std::uint8_t kCommandEnableMotor = 0x01;

struct CommandPacket {
  std::uint32_t seq = 0;        // incremented by the sender for every packet
  std::int64_t stamp_ns = 0;    // sender's CLOCK_MONOTONIC
  CommandMode mode = CommandMode::kAcceleration;
  std::uint8_t flags = 0;       // kCommandEnable*
  float value = 0.0f;           // see CommandMode
  std::uint32_t ack_seq = 0;    // seq of the last telemetry the sender had received
};

// Telemetry status flags.
inline constexpr std::uint16_t kStatusMotorEnabled = 0x0001;
inline constexpr std::uint16_t kStatusSpeedTrip = 0x0002;    // rig's own speed protection
inline constexpr std::uint16_t kStatusFault = 0x0004;        // any other rig fault
inline constexpr std::uint16_t kStatusCommandTimeout = 0x0008;  // rig saw no command for 100 ms
inline constexpr std::uint16_t kStatusVirtual = 0x8000;      // a simulated rig

struct TelemetryPacket {
  std::uint32_t seq = 0;
  std::int64_t stamp_ns = 0;      // rig clock at the encoder sample
  std::int32_t counts_theta = 0;  // accumulated (unwrapped) encoder counts since power-up
  std::int32_t counts_alpha = 0;
  std::int32_t counts_beta = 0;
  std::uint32_t command_seq = 0;  // seq of the last command applied
  std::uint16_t status = 0;       // kStatus*
  float applied = 0.0f;           // arm acceleration applied over the last cycle [rad/s^2]
};

using Buffer = std::array<std::uint8_t, kMaxPacketSize>;

// Without a key: version 1, kCommandSize / kTelemetrySize bytes. With one: version 2 and the tag
// of every byte before it appended (kTagSize more). Returns the packet's size.
std::size_t encode(const CommandPacket& p, Buffer& out, const HmacSha256* key = nullptr);
std::size_t encode(const TelemetryPacket& p, Buffer& out, const HmacSha256* key = nullptr);

enum class DecodeError {
  kNone,
  kWrongSize,    // not the packet type's fixed size
  kBadMagic,
  kBadVersion,
  kWrongType,    // a valid packet of the other type, or an unknown type
  kBadChecksum,
  kBadTag,       // a key is configured and the packet has no tag (version 1) or a wrong one
  kUnexpectedTag,  // an authenticated packet (version 2) where no key is configured
  kBadValue,     // a field out of range (non-finite value, unknown mode)
};
std::string_view to_string(DecodeError e);

// With a key only version 2 with a valid tag passes; without one only version 1.
DecodeError decode(std::span<const std::uint8_t> bytes, CommandPacket& out, const HmacSha256* key = nullptr);
DecodeError decode(std::span<const std::uint8_t> bytes, TelemetryPacket& out, const HmacSha256* key = nullptr);

// CRC-32 (IEEE 802.3, reflected, init and final xor 0xFFFFFFFF): crc32("123456789") = 0xCBF43926.
std::uint32_t crc32(std::span<const std::uint8_t> bytes);

// Sequence numbers are 32-bit and wrap; "newer" uses serial-number arithmetic (RFC 1982).
// A packet at most kWindow ahead of the newest accepted is accepted; one not newer is refused
// (a duplicate or replay, or out of order). One further away, either way, is a jump: refused and
// held as a candidate, and accepted (a resync) only when the next packet continues it (1..kWindow
// after it) and both are stamped after the newest accepted packet. So one forged or replayed
// packet far ahead never moves the window (the real peer's next packet is still in it), replays
// of older packets never resync (their stamps are older), and a peer that restarted or lost more
// than kWindow packets is accepted again at its second packet.
class SequenceTracker {
 public:
  static constexpr std::uint32_t kWindow = 100;  // 100 ms at 1 kHz: the rig's command timeout
  enum class Verdict {
    kFirst,       // the first packet seen: accepted
    kNext,        // exactly the successor of the newest: accepted
    kGap,         // newer within the window, lost() packets missing in between: accepted
    kResync,      // a jump confirmed by its successor: accepted
    kDuplicate,   // the newest again: refused
    kOutOfOrder,  // older than the newest: refused
    kJump,        // beyond the window: refused, held as the candidate of a resync
  };
  static bool accepted(Verdict v) { return v <= Verdict::kResync; }
  Verdict accept(std::uint32_t seq, std::int64_t stamp_ns);
  // Forgets the peer's sequence (a new peer pairs). With keep_stamp_floor the new peer's first
  // packet must still be stamped after the newest accepted one (no replay of an older session).
  void reset(bool keep_stamp_floor);
  std::uint64_t lost() const { return lost_; }              // total missing in gaps
  std::uint64_t out_of_order() const { return out_of_order_; }  // older, in the window or beyond
  std::uint64_t duplicates() const { return duplicates_; }
  std::uint64_t jumps() const { return jumps_; }                // ahead, beyond the window
  std::uint64_t resyncs() const { return resyncs_; }

 private:
  bool started_ = false, floor_ = false, candidate_ = false;
  std::uint32_t newest_ = 0, candidate_seq_ = 0;
  std::int64_t newest_stamp_ = 0, candidate_stamp_ = 0;
  std::uint64_t lost_ = 0, out_of_order_ = 0, duplicates_ = 0, jumps_ = 0, resyncs_ = 0;
};

}  // namespace rdip::rig
