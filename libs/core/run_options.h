// The options that shape a run, saved beside it and compared on --resume (rdip-lab finetune's
// OUT.args, the learner's learner.args): every option's value, given or its default, numbers in
// one spelling. The file is "NAME VALUE" a line, "  (default)" after those not given. A resume
// with any other value is refused, naming the option, unless the option is one that may change.
// core/command_line.h reads them from a parsed CLI11 command (run_options_of). Header-only.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/binary_io.h"
#include "core/format.h"
#include "core/result.h"

namespace rdip {

struct RunOption {
  std::string name, value;
  bool given = true;  // on the command line (else the default)
};

constexpr const char* kRunOptionDefaultMark = "  (default)";

// A number in one spelling (1e-4 and 0.0001 are one value; digits alone stay as they are);
// anything else as it is.
inline std::string canonical_value(const std::string& v) {
  // A whole number as written: its digits (a seed beyond 2^53 is not rounded to another's).
  if (!v.empty() && v.find_first_not_of("0123456789") == std::string::npos) return v;
  const std::optional<double> parsed = number_in(v);  // the parse checks' own (core/format.h)
  if (!parsed || !std::isfinite(*parsed)) return v;
  const double x = *parsed;
  char buf[32];
  if (x == std::floor(x) && std::abs(x) < 1e15) {
    std::snprintf(buf, sizeof buf, "%lld", static_cast<long long>(x));
    return buf;
  }
  for (int digits = 1; digits <= 17; ++digits) {  // the shortest spelling that reads back as x
    std::snprintf(buf, sizeof buf, "%.*g", digits, x);
    if (std::strtod(buf, nullptr) == x) break;
  }
  return buf;
}

// A float option's value in one spelling: the shortest that reads back as the same float (a float
// given as 0.0003 and as 0.000300000014 is one value); anything else as it is.
inline std::string canonical_float_value(const std::string& v) {
  const char* begin = v.c_str();
  char* end = nullptr;
  const float x = std::strtof(begin, &end);
  if (v.empty() || end != begin + v.size() || !std::isfinite(x)) return v;
  char buf[32];
  for (int digits = 1; digits <= 9; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, static_cast<double>(x));
    if (std::strtof(buf, nullptr) == x) break;
  }
  return buf;
}

// The file's text: "NAME VALUE" a line, the default mark after those not given.
inline std::string run_options_text(const std::vector<RunOption>& options) {
  std::string text;
  for (const auto& o : options) text += o.name + ' ' + o.value + (o.given ? "" : kRunOptionDefaultMark) + "\n";
  return text;
}

inline Status save_run_options(const std::string& path, const std::vector<RunOption>& options) {
  return write_text_atomically(path, run_options_text(options));
}

// The saved options, or nullopt when `path` cannot be read (a run from before it was saved).
inline std::optional<std::vector<RunOption>> load_run_options(const std::string& path) {
  std::ifstream in(path);
  if (!in) return std::nullopt;
  std::vector<RunOption> out;
  const std::string mark = kRunOptionDefaultMark;
  for (std::string line; std::getline(in, line);) {
    RunOption o;
    if (line.size() >= mark.size() && line.compare(line.size() - mark.size(), mark.size(), mark) == 0)
      line.resize(line.size() - mark.size()), o.given = false;
    const std::size_t space = line.find(' ');
    o.name = line.substr(0, space);
    o.value = space == std::string::npos ? "" : line.substr(space + 1);
    if (!o.name.empty()) out.push_back(o);
  }
  return out;
}

inline std::string run_option_text(const RunOption& o) {
  return "'" + o.name + (o.value.empty() ? "" : " " + o.value) + "'" + (o.given ? "" : " (the default)");
}

// On --resume: the first option whose value differs between the run's saved options (read from
// `path`) and those given, as "--resume: the run's options (PATH) have 'X a', given 'X b': give
// the run's options (MAY_CHANGE)"; empty when none. An option only one side names, left at its
// default on the other (added or removed since the run began), changes nothing.
inline std::string run_options_difference(const std::vector<RunOption>& saved_list,
                                          const std::vector<RunOption>& given_list, const std::string& path,
                                          const std::string& may_change) {
  std::map<std::string, RunOption> saved, given;
  for (const auto& o : saved_list) saved[o.name] = o;
  for (const auto& o : given_list) given[o.name] = o;
  for (const auto* side : {&saved, &given})
    for (const auto& [name, option] : *side) {
      const auto s = saved.find(name), g = given.find(name);
      if (s != saved.end() && g != given.end() && s->second.value == g->second.value) continue;
      if ((s == saved.end() && !g->second.given) || (g == given.end() && !s->second.given)) continue;
      return "--resume: the run's options (" + path + ") have " +
             (s == saved.end() ? "no " + name : run_option_text(s->second)) + ", given " +
             (g == given.end() ? "no " + name : run_option_text(g->second)) + ": give the run's options (" +
             may_change + ")";
    }
  return "";
}

}  // namespace rdip
