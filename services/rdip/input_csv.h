// The held-input CSV of `rdip sim --input`: a header naming the columns `u` and either `t` or
// `t_start` (in any order, nothing else), then one row per input segment. Each u is held from its
// time until the next row's time, the last one to the end of the run (model::InputSegment).
// Every error names the source and the line: "input.csv:4: time 0.0005 s is not a multiple of
// dt (0.001 s)". Pure functions; errors are values.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "core/result.h"
#include "model/simulate.h"

namespace rdip::cli {

// A number that fills the whole of `text` (surrounding blanks and a leading '+' allowed), in the
// C locale whatever the process locale; "nan" and "inf" parse, callers decide about finiteness.
std::optional<double> parse_number(std::string_view text);

// Rows must be finite, start at t = 0, strictly increase and be whole multiples of dt (which
// must be > 0). Blank lines are skipped and CRLF line ends accepted, for files from spreadsheets.
// Times beyond the run's duration are allowed: those segments are never reached.
Result<model::InputSignal> parse_input_csv(std::string_view text, std::string_view source,
                                           double dt);
// Reads the file at `path` and parses it with `path` as the source in messages.
Result<model::InputSignal> load_input_csv(const std::string& path, double dt);

}  // namespace rdip::cli
