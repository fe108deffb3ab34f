// The receiving end of the rig link (docs/rig_protocol.md, "Validation"): one datagram at a time,
// checked in the documented order -- framing, CRC, tag, field ranges, sender, sequence -- and
// counted by the reason it was refused. The sender must be the configured peer (address and
// port: the bridge's rig), or, with no peer configured (the rig), the one paired with: the sender
// of the first packet accepted, kept until it has been silent for `repair_after_ns`.
// Single-threaded (the loop that owns the socket); receive() does not allocate.
#pragma once

#include <cstdint>
#include <span>

#include "rig_protocol/hmac.h"
#include "rig_protocol/packet.h"
#include "rig_protocol/udp.h"

namespace rdip::rig {

struct LinkCounters {
  std::uint64_t packets = 0;       // every datagram
  std::uint64_t malformed = 0;     // framing, field range, an unexpected tag
  std::uint64_t bad_checksum = 0;  // CRC-32
  std::uint64_t bad_tag = 0;       // with a key: no tag or a wrong one
  std::uint64_t foreign = 0;       // a valid packet from another endpoint than the peer's
  std::uint64_t out_of_order = 0;  // not newer than the newest accepted (duplicates, replays)
  std::uint64_t jumps = 0;         // ahead beyond the sequence window, not trusted
  std::uint64_t resyncs = 0;       // jumps confirmed by their successor
  std::uint64_t lost = 0;          // missing in the gaps of accepted packets
};

bool same_endpoint(const Endpoint& a, const Endpoint& b);

class LinkReceiver {
 public:
  // `key`: the link's key (nullptr: an insecure link; not owned, must outlive this). `peer`: the
  // only sender accepted (invalid: pair, re-pairing after repair_after_ns of silence).
  LinkReceiver(const HmacSha256* key, const Endpoint& peer, std::int64_t repair_after_ns = 100'000'000);

  // Datagram `bytes` of full length `n` (UdpSocket::recv) from `from`, at now_ns: true when it is
  // accepted, with the packet in `out`.
  template <class Packet>
  bool receive(std::span<const std::uint8_t> bytes, long n, const Endpoint& from, std::int64_t now_ns, Packet& out) {
    Packet p;
    const DecodeError e = n > static_cast<long>(bytes.size())
                              ? DecodeError::kWrongSize
                              : decode(bytes.first(static_cast<std::size_t>(n)), p, key_);
    if (!admit(e, from, p.seq, p.stamp_ns, now_ns)) return false;
    out = p;
    return true;
  }

  // The endpoint accepted packets come from (invalid until one is paired).
  const Endpoint& peer() const { return peer_; }
  bool authenticated() const { return key_ != nullptr; }
  LinkCounters counters() const;

 private:
  bool admit(DecodeError e, const Endpoint& from, std::uint32_t seq, std::int64_t stamp_ns, std::int64_t now_ns);

  const HmacSha256* key_;
  const bool configured_;
  const std::int64_t repair_after_ns_;
  Endpoint peer_;
  std::int64_t last_accepted_ns_ = 0;
  SequenceTracker seq_;
  LinkCounters n_;
};

}  // namespace rdip::rig
