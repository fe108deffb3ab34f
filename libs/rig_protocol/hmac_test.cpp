// HMAC-SHA256 against RFC 4231's test vectors and OpenSSL's own HMAC(); the authenticated packet
// against docs/rig_protocol.md's example (computed independently with Python's hmac and zlib).
#include "rig_protocol/hmac.h"

#include <gtest/gtest.h>
#include <openssl/evp.h>
#include <openssl/hmac.h>

#include <string>
#include <string_view>
#include <vector>

#include "core/rng.h"
#include "rig_protocol/link_key.h"
#include "rig_protocol/packet.h"

namespace rdip::rig {
namespace {

std::span<const std::uint8_t> bytes(std::string_view s) { return {reinterpret_cast<const std::uint8_t*>(s.data()), s.size()}; }

std::string hex(std::span<const std::uint8_t> b) {
  static constexpr char d[] = "0123456789abcdef";
  std::string s;
  for (std::uint8_t v : b) s += d[v >> 4], s += d[v & 15];
  return s;
}

TEST(HmacSha256, MatchesRfc4231) {
  // Test case 1: a 20-byte key.
  EXPECT_EQ(hex(HmacSha256(std::vector<std::uint8_t>(20, 0x0b)).tag(bytes("Hi There"))),
            "b0344c61d8db38535ca8afceaf0bf12b881dc200c9833da726e9376c2e32cff7");
  // Test case 2: a key shorter than the hash.
  EXPECT_EQ(hex(HmacSha256(bytes("Jefe")).tag(bytes("what do ya want for nothing?"))),
            "5bdcc146bf60754e6a042426089575c75a003f089d2739839dec58b964ec3843");
  // Test case 6: a key longer than SHA-256's block, hashed first.
  EXPECT_EQ(hex(HmacSha256(std::vector<std::uint8_t>(131, 0xaa))
                    .tag(bytes("Test Using Larger Than Block-Size Key - Hash Key First"))),
            "60e431591ee0b67f0d8a26aacbf5b77f8e0bc6213728c5140546040f0ee37f54");
}

TEST(HmacSha256, AgreesWithOpensslsHmacAndVerifiesOnlyItsOwnTag) {
  Rng rng(7);
  for (int trial = 0; trial < 50; ++trial) {
    std::vector<std::uint8_t> key(1 + trial * 3 % 100), msg(trial * 7 % 200);
    for (auto& v : key) v = static_cast<std::uint8_t>(rng.next_u64() & 0xff);
    for (auto& v : msg) v = static_cast<std::uint8_t>(rng.next_u64() & 0xff);
    const HmacSha256 h(key);
    const Tag t = h.tag(msg);
    Tag want{};
    unsigned n = 0;
    ASSERT_NE(HMAC(EVP_sha256(), key.data(), static_cast<int>(key.size()), msg.data(), msg.size(), want.data(), &n),
              nullptr);
    ASSERT_EQ(n, kTagSize);
    EXPECT_EQ(t, want) << trial;
    EXPECT_TRUE(h.verify(msg, t));
    Tag bad = t;
    bad[static_cast<std::size_t>(trial) % kTagSize] ^= 1;
    EXPECT_FALSE(h.verify(msg, bad));
  }
}

// docs/rig_protocol.md, "Authentication": the example command packet, key 00 01 .. 1f.
TEST(AuthenticatedPacket, MatchesTheDocumentedExample) {
  LinkKey key{};
  for (std::size_t i = 0; i < key.size(); ++i) key[i] = static_cast<std::uint8_t>(i);
  const HmacSha256 h(key);
  Buffer b;
  const CommandPacket p{.seq = 1, .stamp_ns = 1'000'000, .mode = CommandMode::kAcceleration,
                        .flags = kCommandEnableMotor, .value = 2.5f, .ack_seq = 7};
  ASSERT_EQ(encode(p, b, &h), kCommandSize + kTagSize);
  EXPECT_EQ(hex({b.data(), kCommandSize}), "445202010100000040420f0000000000000100000000204007000000f818ce02");
  EXPECT_EQ(hex({b.data() + kCommandSize, kTagSize}), "cc4daaed395fd8b0390609d0dfc112eeee45d5e6a951318a25b254f22e3bcf26");
  CommandPacket q;
  ASSERT_EQ(decode({b.data(), kCommandSize + kTagSize}, q, &h), DecodeError::kNone);
  EXPECT_EQ(q.value, 2.5f);
  EXPECT_EQ(q.ack_seq, 7u);
}

TEST(AuthenticatedPacket, WrongKeyMissingTagFlippedBitsAndAnUnexpectedTagAreRefused) {
  LinkKey k1{}, k2{};
  k1.fill(1), k2.fill(2);
  const HmacSha256 h1(k1), h2(k2);
  Buffer b;
  const std::size_t n = encode(TelemetryPacket{.seq = 3, .counts_theta = 100}, b, &h1);
  ASSERT_EQ(n, kTelemetrySize + kTagSize);
  EXPECT_EQ(b[2], kVersionAuthenticated);
  TelemetryPacket t;
  EXPECT_EQ(decode({b.data(), n}, t, &h1), DecodeError::kNone);
  EXPECT_EQ(t.counts_theta, 100);
  EXPECT_EQ(decode({b.data(), n}, t, &h2), DecodeError::kBadTag);      // another key
  EXPECT_EQ(decode({b.data(), n}, t), DecodeError::kUnexpectedTag);    // an insecure receiver
  EXPECT_EQ(decode({b.data(), n - 1}, t, &h1), DecodeError::kWrongSize);
  for (std::size_t byte = kTelemetrySize; byte < n; ++byte) {  // every bit of the tag counts
    for (int bit = 0; bit < 8; ++bit) {
      Buffer c = b;
      c[byte] ^= static_cast<std::uint8_t>(1u << bit);
      EXPECT_EQ(decode({c.data(), n}, t, &h1), DecodeError::kBadTag) << byte;
    }
  }
  // A plain packet (no tag) where a key is configured; a tagged one relabelled as plain.
  const std::size_t plain = encode(TelemetryPacket{.seq = 3}, b);
  EXPECT_EQ(decode({b.data(), plain}, t, &h1), DecodeError::kBadTag);
  encode(TelemetryPacket{.seq = 3}, b, &h1);
  b[2] = kVersion;
  // the CRC covers the version: a relabelled packet fails it
  EXPECT_EQ(decode({b.data(), kTelemetrySize}, t, &h1), DecodeError::kBadChecksum);
}

}  // namespace
}  // namespace rdip::rig
