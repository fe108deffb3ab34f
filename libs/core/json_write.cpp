#include "core/json_write.h"

#include <charconv>
#include <cmath>
#include <cstdio>

namespace rdip {

namespace {

double read_back(const char* format, int precision, double v) {
  if (!std::isfinite(v)) return v;
  char buf[400];  // "%.Nf" of 1e308 has 309 digits before the point
  const int n = std::snprintf(buf, sizeof buf, format, precision, v);
  double out = v;
  if (n > 0 && n < static_cast<int>(sizeof buf)) std::from_chars(buf, buf + n, out);
  return out;
}

bool plain(const Json& j) { return !j.is_structured(); }

bool plain_array(const Json& j) {
  if (!j.is_array()) return false;
  for (const Json& e : j)
    if (!plain(e)) return false;
  return true;
}

bool one_line(const Json& j) {
  if (plain(j) || plain_array(j)) return true;
  if (!j.is_object()) return false;
  for (const auto& [key, value] : j.items())
    if (!plain(value) && !plain_array(value)) return false;
  return true;
}

std::string scalar(const Json& j) {
  if (j.is_number_float() && !std::isfinite(j.get<double>())) return "null";
  return j.dump(-1, ' ', false, Json::error_handler_t::replace);
}

std::string key_text(const std::string& key) { return scalar(Json(key)) + ": "; }

void write(const Json& j, int indent, std::string& out) {
  if (plain(j)) {
    out += scalar(j);
    return;
  }
  const bool array = j.is_array();
  if (j.empty()) {
    out += array ? "[]" : "{}";
    return;
  }
  const bool inline_items = one_line(j);
  const std::string pad(static_cast<std::size_t>(indent + 2), ' ');
  out += array ? '[' : '{';
  bool first = true;
  for (const auto& [key, value] : j.items()) {
    if (!first) out += ',';
    if (!inline_items)
      out.append(1, '\n').append(pad);
    else if (!first)
      out += ' ';
    first = false;
    if (!array) out += key_text(key);
    write(value, indent + 2, out);
  }
  if (!inline_items) out.append(1, '\n').append(static_cast<std::size_t>(indent), ' ');
  out += array ? ']' : '}';
}

}  // namespace

double decimals(double v, int places) { return read_back("%.*f", places, v); }

double significant(double v, int digits) { return read_back("%.*g", digits, v); }

std::string json_text(const Json& j) {
  std::string out;
  write(j, 0, out);
  return out;
}

}  // namespace rdip
