#include "rig_protocol/link_key.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "core/binary_io.h"

namespace rdip::rig {

namespace {
int hex_value(std::uint8_t c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}
}  // namespace

Result<LinkKey> read_link_key(const std::string& path) {
  struct stat st{};
  if (::stat(path.c_str(), &st) != 0)
    return Error{"link key file " + path + ": " + std::strerror(errno)};
  if (st.st_mode & (S_IRWXG | S_IRWXO)) {
    char mode[8];
    std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(st.st_mode & 07777));
    return Error{"link key file " + path + " is accessible by group or others (mode " + mode + "): chmod 600 it"};
  }
  auto bytes = read_file(path);
  if (!bytes) return Error{"link key file " + path + ": " + bytes.message()};
  std::vector<std::uint8_t>& b = *bytes;
  if (!b.empty() && b.back() == '\n') b.pop_back();
  if (!b.empty() && b.back() == '\r') b.pop_back();
  if (b.size() != 2 * kKeySize)
    return Error{"link key file " + path + " must hold 64 hex digits (32 bytes), found " + std::to_string(b.size()) +
                 " characters"};
  LinkKey key;
  for (std::size_t i = 0; i < kKeySize; ++i) {
    const int hi = hex_value(b[2 * i]), lo = hex_value(b[2 * i + 1]);
    if (hi < 0 || lo < 0)
      return Error{"link key file " + path + ": character " + std::to_string(2 * i + (hi < 0 ? 1 : 2)) +
                   " is not a hex digit"};
    key[i] = static_cast<std::uint8_t>(hi << 4 | lo);
  }
  return key;
}

std::string link_security_problem(const std::string& key_file, bool insecure_link) {
  if (!key_file.empty() && insecure_link) return "--link-key and --insecure-link exclude each other";
  if (key_file.empty() && !insecure_link)
    return "the rig link needs --link-key FILE (HMAC-SHA256, docs/rig_protocol.md) or, to run it "
           "unauthenticated, an explicit --insecure-link";
  return "";
}

std::string format_link_key(const LinkKey& key) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string s;
  for (std::uint8_t v : key) s += kDigits[v >> 4], s += kDigits[v & 15];
  return s + "\n";
}

}  // namespace rdip::rig
