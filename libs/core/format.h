// Numbers in messages and text files: %g with a chosen number of significant digits
// (10 for messages, 17 where the text must read back as the same double).
#pragma once

#include <cstdio>
#include <string>

namespace rdip {

inline std::string format_number(double v, int significant_digits = 10) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", significant_digits, v);
  return buf;
}

}  // namespace rdip
