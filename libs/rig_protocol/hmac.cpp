// The SHA256_* functions are deprecated in OpenSSL 3 in favour of EVP, whose contexts cannot be
// copied without a heap allocation; their plain-struct state is what makes tag() allocation-free.
#define OPENSSL_SUPPRESS_DEPRECATED
#include "rig_protocol/hmac.h"

#include <openssl/crypto.h>

#include <algorithm>

namespace rdip::rig {

namespace {
constexpr std::size_t kBlock = 64;  // SHA-256's block size [bytes]
}

HmacSha256::HmacSha256(std::span<const std::uint8_t> key) {
  // RFC 2104: a key longer than the block is hashed first; shorter ones are padded with zeros.
  std::array<std::uint8_t, kBlock> k{};
  if (key.size() > kBlock)
    SHA256(key.data(), key.size(), k.data());
  else
    std::copy(key.begin(), key.end(), k.begin());
  std::array<std::uint8_t, kBlock> pad;
  for (std::size_t i = 0; i < kBlock; ++i) pad[i] = k[i] ^ 0x36;
  SHA256_Init(&inner_);
  SHA256_Update(&inner_, pad.data(), kBlock);
  for (std::size_t i = 0; i < kBlock; ++i) pad[i] = k[i] ^ 0x5c;
  SHA256_Init(&outer_);
  SHA256_Update(&outer_, pad.data(), kBlock);
  OPENSSL_cleanse(k.data(), k.size());
  OPENSSL_cleanse(pad.data(), pad.size());
}

Tag HmacSha256::tag(std::span<const std::uint8_t> message) const {
  // HMAC(K, m) = H((K ^ opad) || H((K ^ ipad) || m))
  Tag inner_hash, out;
  SHA256_CTX c = inner_;
  SHA256_Update(&c, message.data(), message.size());
  SHA256_Final(inner_hash.data(), &c);
  c = outer_;
  SHA256_Update(&c, inner_hash.data(), inner_hash.size());
  SHA256_Final(out.data(), &c);
  return out;
}

bool HmacSha256::verify(std::span<const std::uint8_t> message, std::span<const std::uint8_t, kTagSize> tag) const {
  const Tag t = this->tag(message);
  return CRYPTO_memcmp(t.data(), tag.data(), kTagSize) == 0;
}

}  // namespace rdip::rig
