#include "rig_protocol/link.h"

namespace rdip::rig {

bool same_endpoint(const Endpoint& a, const Endpoint& b) {
  return a.valid && b.valid && a.addr.sin_addr.s_addr == b.addr.sin_addr.s_addr && a.addr.sin_port == b.addr.sin_port;
}

LinkReceiver::LinkReceiver(const HmacSha256* key, const Endpoint& peer, std::int64_t repair_after_ns)
    : key_(key), configured_(peer.valid), repair_after_ns_(repair_after_ns), peer_(peer) {}

bool LinkReceiver::admit(DecodeError e, const Endpoint& from, std::uint32_t seq, std::int64_t stamp_ns,
                         std::int64_t now_ns) {
  ++n_.packets;
  switch (e) {
    case DecodeError::kNone: break;
    case DecodeError::kBadChecksum: ++n_.bad_checksum; return false;
    case DecodeError::kBadTag: ++n_.bad_tag; return false;
    default: ++n_.malformed; return false;
  }
  const bool from_peer = same_endpoint(from, peer_);
  if (!from_peer) {
    const bool may_pair = !configured_ && (!peer_.valid || now_ns - last_accepted_ns_ > repair_after_ns_);
    if (!may_pair) {
      ++n_.foreign;
      return false;
    }
    // A new peer: its own sequence, but on an authenticated link no older stamp than the last
    // accepted (a recorded session replayed from elsewhere does not pair).
    seq_.reset(key_ != nullptr);
  }
  if (!SequenceTracker::accepted(seq_.accept(seq, stamp_ns))) return false;
  if (!from_peer) peer_ = from;
  last_accepted_ns_ = now_ns;
  return true;
}

LinkCounters LinkReceiver::counters() const {
  LinkCounters c = n_;
  c.out_of_order = seq_.out_of_order() + seq_.duplicates();
  c.jumps = seq_.jumps();
  c.resyncs = seq_.resyncs();
  c.lost = seq_.lost();
  return c;
}

}  // namespace rdip::rig
