// HMAC-SHA256 (RFC 2104 over SHA-256, FIPS 180-4; libcrypto's SHA256_* for the hash) for the rig
// link's authenticated packets (docs/rig_protocol.md, "Authentication"). The key's inner and outer
// hash states are computed once at construction, so tagging a packet costs four SHA-256 blocks
// and never allocates: OpenSSL 3's EVP_MAC re-initialisation duplicates provider contexts on the
// heap, which the 1 kHz loops must not do. Checked against RFC 4231's vectors and OpenSSL's HMAC()
// in hmac_test.cpp. Immutable after construction: tag() and verify() may be called from any thread.
#pragma once

#include <openssl/sha.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace rdip::rig {

inline constexpr std::size_t kTagSize = 32;  // HMAC-SHA256, not truncated
using Tag = std::array<std::uint8_t, kTagSize>;

class HmacSha256 {
 public:
  explicit HmacSha256(std::span<const std::uint8_t> key);
  Tag tag(std::span<const std::uint8_t> message) const;
  // True when `tag` is the message's tag; compares in constant time (CRYPTO_memcmp).
  bool verify(std::span<const std::uint8_t> message, std::span<const std::uint8_t, kTagSize> tag) const;

 private:
  SHA256_CTX inner_{}, outer_{};  // after (K xor ipad) and (K xor opad): RFC 2104, section 2
};

}  // namespace rdip::rig
