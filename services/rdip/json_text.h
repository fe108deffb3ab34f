// A string as a JSON string literal, for the subcommands' hand-written JSON reports.
#pragma once

#include <string>

namespace rdip::cli {

inline std::string json_string(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    if (c == '\n') {
      o += "\\n";
      continue;
    }
    o += c;
  }
  return o + "\"";
}

}  // namespace rdip::cli
