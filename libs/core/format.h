// Numbers in messages and text files: %g with a chosen number of significant digits
// (10 for messages, 17 where the text must read back as the same double); and read back.
#pragma once

#include <charconv>
#include <cstdio>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>

namespace rdip {

inline std::string format_number(double v, int significant_digits = 10) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", significant_digits, v);
  return buf;
}

// A number that fills the whole of `text` (a leading '+' allowed), in the C locale whatever the
// process locale; "nan" and "inf" parse, callers decide about them (from_chars rejects the '+'
// that hand-written files use).
inline std::optional<double> number_in(std::string_view text) {
  if (text.size() > 1 && text.front() == '+' && text[1] != '-') text.remove_prefix(1);
  double v = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, v);
  if (text.empty() || ec != std::errc() || ptr != end) return std::nullopt;
  return v;
}

}  // namespace rdip
