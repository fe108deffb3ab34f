#include "rig_protocol/packet.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string_view>

#include "core/constants.h"
#include "rig_protocol/encoders.h"
#include "rig_protocol/udp.h"

namespace rdip::rig {
namespace {

std::span<const std::uint8_t> bytes_of(const Buffer& b, std::size_t n) { return {b.data(), n}; }

TEST(Crc32, MatchesTheStandardCheckValue) {
  const std::string_view s = "123456789";
  EXPECT_EQ(crc32({reinterpret_cast<const std::uint8_t*>(s.data()), s.size()}), 0xCBF43926u);
}

TEST(Packet, CommandRoundTrips) {
  CommandPacket p{.seq = 0xFFFFFFF0u, .stamp_ns = -12345678901, .mode = CommandMode::kVelocity,
                  .flags = kCommandEnableMotor, .value = -3.25f, .ack_seq = 77};
  Buffer b;
  ASSERT_EQ(encode(p, b), kCommandSize);
  CommandPacket q;
  ASSERT_EQ(decode(bytes_of(b, kCommandSize), q), DecodeError::kNone);
  EXPECT_EQ(q.seq, p.seq);
  EXPECT_EQ(q.stamp_ns, p.stamp_ns);
  EXPECT_EQ(q.mode, p.mode);
  EXPECT_EQ(q.flags, p.flags);
  EXPECT_EQ(q.value, p.value);
  EXPECT_EQ(q.ack_seq, p.ack_seq);
}

TEST(Packet, TelemetryRoundTripsAndHasTheDocumentedLayout) {
  TelemetryPacket p{.seq = 5, .stamp_ns = 1'000'000, .counts_theta = -20000, .counts_alpha = 4096,
                    .counts_beta = -1, .command_seq = 4, .status = kStatusMotorEnabled,
                    .applied = 12.5f};
  Buffer b;
  ASSERT_EQ(encode(p, b), kTelemetrySize);
  EXPECT_EQ(b[0], 0x44);  // 0x5244, little-endian
  EXPECT_EQ(b[1], 0x52);
  EXPECT_EQ(b[2], kVersion);
  EXPECT_EQ(b[3], 2);  // telemetry
  EXPECT_EQ(b[4], 5);  // seq, LE
  TelemetryPacket q;
  ASSERT_EQ(decode(bytes_of(b, kTelemetrySize), q), DecodeError::kNone);
  EXPECT_EQ(q.counts_theta, -20000);
  EXPECT_EQ(q.counts_alpha, 4096);
  EXPECT_EQ(q.counts_beta, -1);
  EXPECT_EQ(q.command_seq, 4u);
  EXPECT_EQ(q.status, kStatusMotorEnabled);
  EXPECT_EQ(q.applied, 12.5f);
}

TEST(Packet, MalformedPacketsAreRefusedWithTheReason) {
  CommandPacket p{.seq = 1, .value = 1.0f};
  Buffer b;
  encode(p, b);
  CommandPacket q;
  EXPECT_EQ(decode(bytes_of(b, 8), q), DecodeError::kWrongSize);
  EXPECT_EQ(decode(bytes_of(b, kCommandSize - 1), q), DecodeError::kWrongSize);
  {
    Buffer c = b;
    c[0] ^= 0xFF;
    EXPECT_EQ(decode(bytes_of(c, kCommandSize), q), DecodeError::kBadMagic);
  }
  {
    Buffer c = b;
    c[2] = 9;
    EXPECT_EQ(decode(bytes_of(c, kCommandSize), q), DecodeError::kBadVersion);
  }
  {
    TelemetryPacket t;
    TelemetryPacket tq;
    Buffer c;
    encode(t, c);
    EXPECT_EQ(decode(bytes_of(c, kTelemetrySize), q), DecodeError::kWrongType);
    EXPECT_EQ(decode(bytes_of(b, kCommandSize), tq), DecodeError::kWrongType);
  }
  // Every single-bit flip in the body is caught by the CRC.
  for (std::size_t byte = 4; byte < kCommandSize; ++byte) {
    for (int bit = 0; bit < 8; ++bit) {
      Buffer c = b;
      c[byte] ^= static_cast<std::uint8_t>(1u << bit);
      EXPECT_EQ(decode(bytes_of(c, kCommandSize), q), DecodeError::kBadChecksum) << byte;
    }
  }
  // A well-framed packet carrying NaN is refused as a bad value.
  p.value = std::numeric_limits<float>::quiet_NaN();
  encode(p, b);
  EXPECT_EQ(decode(bytes_of(b, kCommandSize), q), DecodeError::kBadValue);
  EXPECT_FALSE(to_string(DecodeError::kBadChecksum).empty());
}

TEST(SequenceTracker, ClassifiesNextGapsDuplicatesAndOutOfOrderAcrossWrap) {
  SequenceTracker t;
  using V = SequenceTracker::Verdict;
  std::int64_t stamp = 0;
  EXPECT_EQ(t.accept(0xFFFFFFFEu, ++stamp), V::kFirst);
  EXPECT_EQ(t.accept(0xFFFFFFFFu, ++stamp), V::kNext);
  EXPECT_EQ(t.accept(0u, ++stamp), V::kNext);  // wraps
  EXPECT_EQ(t.accept(3u, ++stamp), V::kGap);
  EXPECT_EQ(t.lost(), 2u);
  EXPECT_EQ(t.accept(3u, ++stamp), V::kDuplicate);
  EXPECT_EQ(t.accept(2u, ++stamp), V::kOutOfOrder);
  EXPECT_EQ(t.accept(0xFFFFFFFFu, ++stamp), V::kOutOfOrder);
  EXPECT_EQ(t.out_of_order(), 2u);
  EXPECT_EQ(t.duplicates(), 1u);
  EXPECT_EQ(t.accept(4u, ++stamp), V::kNext);
  EXPECT_EQ(t.accept(4u + SequenceTracker::kWindow, ++stamp), V::kGap);  // the window's edge
  EXPECT_EQ(t.jumps(), 0u);
}

TEST(Encoders, QuantiseAtThePapersResolutions) {
  const EncoderSpec e;
  const double two_pi = kTwoPi;
  EXPECT_EQ(angle_to_counts(two_pi, e.counts_theta), 20000);
  EXPECT_EQ(angle_to_counts(-1e-9, e.counts_beta), -1);
  for (double a : {-3.0, -0.1, 0.0, 0.7, 2.9}) {
    const double back = counts_to_angle(angle_to_counts(a, e.counts_beta), e.counts_beta);
    EXPECT_LE(a - back, two_pi / 4096 + 1e-12);
    EXPECT_GE(a - back, 0.0);
  }
}

TEST(RateEstimator, RecoversAConstantRateFromQuantisedCounts) {
  RateEstimator est(5);
  const int cpr = 4096;
  double rate = 0;
  for (int k = 0; k < 100; ++k) {
    const double t = 1e-3 * k;
    rate = est.add(static_cast<std::int64_t>(1e6 * k), counts_to_angle(angle_to_counts(2.0 * t, cpr), cpr));
  }
  // Window of 5 ms at 4096 counts/rev: one count is 1.53e-3 rad, so the error is below 0.31 rad/s.
  EXPECT_NEAR(rate, 2.0, 0.31);
}

TEST(Udp, LoopbackDatagramArrivesAndOversizeIsReportedAtFullLength) {
  auto a = UdpSocket::bind("127.0.0.1", 0);
  auto b = UdpSocket::bind("127.0.0.1", 0);
  ASSERT_TRUE(a && b);
  auto to = make_endpoint("127.0.0.1", b->port());
  ASSERT_TRUE(to);
  Buffer tx;
  const std::size_t n = encode(CommandPacket{.seq = 9}, tx);
  ASSERT_TRUE(a->send({tx.data(), n}, *to));
  ASSERT_TRUE(b->wait_readable(1'000'000'000));
  Buffer rx;
  Endpoint from;
  EXPECT_EQ(b->recv(rx, from), static_cast<long>(n));
  std::array<std::uint8_t, 200> big{};
  ASSERT_TRUE(a->send(big, *to));
  ASSERT_TRUE(b->wait_readable(1'000'000'000));
  EXPECT_EQ(b->recv(rx, from), 200);  // longer than any packet: the caller refuses it by size
  EXPECT_FALSE(make_endpoint("localhost", 1));
  EXPECT_FALSE(UdpSocket::bind("127.0.0.1", 70000));
}

}  // namespace
}  // namespace rdip::rig
