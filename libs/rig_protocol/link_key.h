// The rig link's pre-shared key file (docs/rig_protocol.md, "Key file"): one line of 64 hex
// digits (the 32-byte HMAC-SHA256 key), readable by its owner only. Make one with
//   (umask 077; openssl rand -hex 32 > rig.key)
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "core/result.h"

namespace rdip::rig {

inline constexpr std::size_t kKeySize = 32;
using LinkKey = std::array<std::uint8_t, kKeySize>;

// The key in `path`. Errors name the file and what is wrong: missing or unreadable, readable or
// writable by group or others, not exactly 64 hex digits (a trailing newline is allowed).
Result<LinkKey> read_link_key(const std::string& path);

// The choice every end of the link must make explicitly: "" when exactly one of a key file and
// --insecure-link is given, else the one-line problem (naming both options).
std::string link_security_problem(const std::string& key_file, bool insecure_link);

// The file's text for `key` (64 lower-case hex digits and a newline).
std::string format_link_key(const LinkKey& key);

}  // namespace rdip::rig
