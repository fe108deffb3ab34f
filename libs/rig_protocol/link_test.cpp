// The sequence window's jumps and resyncs, the receiving end's checks and pairing, and the key file.
#include "rig_protocol/link.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>
#include <fstream>

#include "rig_protocol/link_key.h"

namespace rdip::rig {
namespace {

using V = SequenceTracker::Verdict;

TEST(SequenceTracker, AJumpBeyondTheWindowIsHeldAndNeverLocksThePeerOut) {
  SequenceTracker t;
  std::int64_t stamp = 100;
  ASSERT_EQ(t.accept(10, ++stamp), V::kFirst);
  EXPECT_EQ(t.accept(10 + 1'000'000'000u, ++stamp), V::kJump);  // one forged or stray packet far ahead
  EXPECT_EQ(t.accept(11, ++stamp), V::kNext);                   // the real peer goes on
  EXPECT_EQ(t.accept(12, ++stamp), V::kNext);
  EXPECT_EQ(t.accept(12 + SequenceTracker::kWindow + 1, ++stamp), V::kJump);
  EXPECT_EQ(t.accept(13, ++stamp), V::kNext);
  EXPECT_EQ(t.jumps(), 2u);
  EXPECT_EQ(t.resyncs(), 0u);
}

TEST(SequenceTracker, APeerThatRestartedOrLostMoreThanTheWindowResyncsAtItsSecondPacket) {
  SequenceTracker t;
  std::int64_t stamp = 100;
  ASSERT_EQ(t.accept(5000, ++stamp), V::kFirst);
  EXPECT_EQ(t.accept(1, ++stamp), V::kJump);     // restarted: its sequence begins again
  EXPECT_EQ(t.accept(2, ++stamp), V::kResync);
  EXPECT_EQ(t.accept(3, ++stamp), V::kNext);
  EXPECT_EQ(t.accept(503, ++stamp), V::kJump);   // 500 packets lost
  EXPECT_EQ(t.accept(504, ++stamp), V::kResync);
  EXPECT_EQ(t.resyncs(), 2u);
}

TEST(SequenceTracker, ReplayedPacketsNeverResyncBecauseTheirStampsAreOlder) {
  SequenceTracker t;
  std::int64_t stamp = 1000;
  for (std::uint32_t s = 1; s <= 500; ++s) ASSERT_TRUE(SequenceTracker::accepted(t.accept(s, stamp + s)));
  // A recording of packets 1..300 played back: inside the window refused as old, beyond it jumps
  // whose stamps are older than the newest accepted.
  for (std::uint32_t s = 1; s <= 300; ++s) EXPECT_FALSE(SequenceTracker::accepted(t.accept(s, stamp + s))) << s;
  EXPECT_EQ(t.resyncs(), 0u);
  // A session recorded earlier, ahead in sequence but stamped before: refused too.
  for (std::uint32_t s = 10'000; s < 10'010; ++s) EXPECT_EQ(t.accept(s, s - 9'000), V::kJump);
  EXPECT_EQ(t.accept(501, stamp + 501), V::kNext);
}

TEST(SequenceTracker, AResetKeepsTheStampFloorOnlyWhenAsked) {
  SequenceTracker t;
  ASSERT_EQ(t.accept(7, 5000), V::kFirst);
  t.reset(true);
  EXPECT_EQ(t.accept(1, 4000), V::kJump);  // older than the last accepted: not a fresh peer
  EXPECT_EQ(t.accept(1, 6000), V::kFirst);
  t.reset(false);
  EXPECT_EQ(t.accept(1, 10), V::kFirst);
}

Endpoint endpoint(int port) { return *make_endpoint("127.0.0.1", port); }

std::span<const std::uint8_t> packet(Buffer& b, const CommandPacket& p, const HmacSha256* key) {
  return {b.data(), encode(p, b, key)};
}

TEST(LinkReceiver, AConfiguredPeerIsTheOnlySenderAcceptedAddressAndPort) {
  LinkKey k{};
  k.fill(9);
  const HmacSha256 key(k);
  LinkReceiver rx(&key, endpoint(5000));
  Buffer b;
  CommandPacket out;
  auto send = [&](const CommandPacket& p, const Endpoint& from, const HmacSha256* with) {
    const auto bytes = packet(b, p, with);
    return rx.receive(std::span<const std::uint8_t>(b), static_cast<long>(bytes.size()), from, 0, out);
  };
  EXPECT_TRUE(send({.seq = 1, .stamp_ns = 1}, endpoint(5000), &key));
  EXPECT_FALSE(send({.seq = 2, .stamp_ns = 2}, endpoint(5001), &key));  // another port of the same address
  EXPECT_FALSE(send({.seq = 3, .stamp_ns = 3}, endpoint(5000), nullptr));  // no tag
  LinkKey other{};
  const HmacSha256 wrong(other);
  EXPECT_FALSE(send({.seq = 4, .stamp_ns = 4}, endpoint(5000), &wrong));
  EXPECT_FALSE(send({.seq = 1, .stamp_ns = 1}, endpoint(5000), &key));  // a replay
  EXPECT_TRUE(send({.seq = 5, .stamp_ns = 5}, endpoint(5000), &key));
  EXPECT_EQ(out.seq, 5u);
  const LinkCounters c = rx.counters();
  EXPECT_EQ(c.packets, 6u);
  EXPECT_EQ(c.foreign, 1u);
  EXPECT_EQ(c.bad_tag, 2u);
  EXPECT_EQ(c.out_of_order, 1u);
  EXPECT_EQ(c.lost, 3u);
  EXPECT_FALSE(rx.receive(std::span<const std::uint8_t>(b), 200, endpoint(5000), 0, out));  // oversize
  EXPECT_EQ(rx.counters().malformed, 1u);
}

TEST(LinkReceiver, PairsWithTheFirstSenderAndRepairsOnlyAfterItsSilence) {
  LinkReceiver rx(nullptr, Endpoint{}, 100);  // an insecure link, re-pairing after 100 ns
  Buffer b;
  CommandPacket out;
  auto send = [&](std::uint32_t seq, int port, std::int64_t now) {
    const auto bytes = packet(b, {.seq = seq, .stamp_ns = now}, nullptr);
    return rx.receive(std::span<const std::uint8_t>(b), static_cast<long>(bytes.size()), endpoint(port), now, out);
  };
  EXPECT_FALSE(rx.peer().valid);
  EXPECT_TRUE(send(1, 6000, 10));
  EXPECT_TRUE(same_endpoint(rx.peer(), endpoint(6000)));
  EXPECT_FALSE(send(2, 6001, 50));  // while the peer speaks, another sender is foreign
  EXPECT_TRUE(send(2, 6000, 60));
  EXPECT_TRUE(send(1, 6001, 200));  // the peer silent for over 100 ns: a new one pairs
  EXPECT_TRUE(same_endpoint(rx.peer(), endpoint(6001)));
  EXPECT_FALSE(send(3, 6000, 210));
  EXPECT_EQ(rx.counters().foreign, 2u);
}

std::string temp_file(const std::string& name, const std::string& text, mode_t mode) {
  const auto dir = std::filesystem::temp_directory_path() / "rdip_riglink_link_test";
  std::filesystem::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream(path) << text;
  ::chmod(path.c_str(), mode);
  return path;
}

TEST(LinkKeyFile, ReadsSixtyFourHexDigitsAndRefusesAnythingElseNamingTheFile) {
  LinkKey k;
  for (std::size_t i = 0; i < k.size(); ++i) k[i] = static_cast<std::uint8_t>(0xf0 + i);
  const std::string good = temp_file("good.key", format_link_key(k), 0600);
  auto r = read_link_key(good);
  ASSERT_TRUE(r) << r.message();
  EXPECT_EQ(*r, k);
  r = read_link_key(temp_file("open.key", format_link_key(k), 0644));
  ASSERT_FALSE(r);
  EXPECT_NE(r.message().find("open.key is accessible by group or others (mode 0644): chmod 600 it"), std::string::npos)
      << r.message();
  r = read_link_key(temp_file("short.key", "abcd\n", 0600));
  ASSERT_FALSE(r);
  EXPECT_NE(r.message().find("short.key must hold 64 hex digits (32 bytes), found 4 characters"), std::string::npos)
      << r.message();
  std::string text = format_link_key(k);
  text[10] = 'x';
  r = read_link_key(temp_file("bad.key", text, 0600));
  ASSERT_FALSE(r);
  EXPECT_NE(r.message().find("bad.key: character 11 is not a hex digit"), std::string::npos) << r.message();
  r = read_link_key("/nonexistent/rig.key");
  ASSERT_FALSE(r);
  EXPECT_NE(r.message().find("link key file /nonexistent/rig.key: No such file or directory"), std::string::npos)
      << r.message();
}

}  // namespace
}  // namespace rdip::rig
