// A string as a JSON string literal (RFC 8259 §7), for the hand-written JSON reports: quotes,
// backslashes and every control character escaped, so that any path or name stays valid JSON.
#pragma once

#include <cstdio>
#include <string>

namespace rdip {

inline std::string json_string(const std::string& s) {
  std::string o = "\"";
  for (const char c : s) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '"' || c == '\\') {
      o += '\\';
      o += c;
    } else if (c == '\n') {
      o += "\\n";
    } else if (c == '\t') {
      o += "\\t";
    } else if (c == '\r') {
      o += "\\r";
    } else if (u < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", u);
      o += buf;
    } else {
      o += c;
    }
  }
  return o + "\"";
}

}  // namespace rdip
