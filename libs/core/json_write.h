// JSON documents built as nlohmann::ordered_json (Debian's nlohmann-json3-dev; members in the
// order they are set) and written for reading: a container of plain values on one line, anything
// that holds containers one member per line. The reports, summaries and scenario results use it.
// Nothing here throws: text that is not UTF-8 is written with U+FFFD in place of the bad bytes.
#pragma once

#include <nlohmann/json.hpp>

#include <string>

namespace rdip {

using Json = nlohmann::ordered_json;

// `v` as printf's "%.{places}f" writes it, read back: the double nearest that decimal, which the
// writer prints in its shortest form (0.5000 reads back as 0.5 and is written "0.5"). NaN and
// the infinities pass through (written null).
double decimals(double v, int places);
// `v` to `digits` significant digits, as "%.{digits}g" writes it, read back.
double significant(double v, int digits = 6);

// `j` as text, without a final newline. On one line (", " and ": " between items) when `j` is a
// plain value, an array of plain values, or an object whose members are plain values or arrays of
// plain values; otherwise one element or member per line, indented two spaces a level.
// Numbers in their shortest form that reads back as the same double ("1.0" for 1.0, "0.1");
// NaN and the infinities as null.
std::string json_text(const Json& j);

}  // namespace rdip
