// The command-line parse every service's main begins with (STYLE.md: the same small skeleton):
// --help and --version ("WHO 0.1.0", unless the app sets its own) print and exit 0; any parse error is one line "WHO: message" on stderr
// and exit status 2, before anything starts. A --config file (set_config) is held to the same
// rule: a key that is no option (a misspelling) is an error, not ignored. Header-only, for
// binaries that use CLI11.
#pragma once

#include <CLI/CLI.hpp>

#include <cstdio>
#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/format.h"
#include "core/run_options.h"
#include "core/version.h"

namespace rdip {

// For an unsigned option (a seed, a count): digits only, so that "-1" is refused instead of
// wrapping (CLI11 reads unsigned values with strtoull).
inline CLI::Validator whole_number() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos) return "must be a whole number >= 0, got " + s;
        return "";
      },
      "");
}

// CLI11 validators for a numeric option (CLI::Range lets NaN and "1e400" through): the value as
// typed, so that a bad one is refused naming the flag: "--lr: must be a number > 0, got -1". On a
// list option (a delimiter) they check each element.
// `finite_number`, any finite number; `finite_at_least`, finite and not below lo; `in_range`, within [lo, hi]; `above`, finite and
// greater than lo; `positive()`, > 0 or inf; `interval(lo, hi, "(]")`, with each end open or closed as written.
inline CLI::Validator number_check(std::function<bool(double)> ok, std::string says) {
  return CLI::Validator(
      [ok = std::move(ok), says = std::move(says)](std::string& s) -> std::string {
        const std::optional<double> x = number_in(s);
        return x && ok(*x) ? "" : says + ", got " + s;
      },
      "");
}
inline CLI::Validator finite_number() {
  return number_check([](double x) { return std::isfinite(x); }, "must be a finite number");
}
inline CLI::Validator finite_at_least(double lo) {
  return number_check([lo](double x) { return std::isfinite(x) && x >= lo; }, "must be a finite number >= " + format_number(lo));
}
inline CLI::Validator in_range(double lo, double hi) {
  return number_check([lo, hi](double x) { return x >= lo && x <= hi; },
                      "must be in [" + format_number(lo) + ", " + format_number(hi) + "]");
}
inline CLI::Validator above(double lo) {
  return number_check([lo](double x) { return x > lo && std::isfinite(x); }, "must be a number > " + format_number(lo));
}
// > 0, inf included (an interval that may be "never": a checkpoint or statistics period).
inline CLI::Validator positive() {
  return number_check([](double x) { return x > 0; }, "must be a number > 0 (or inf)");
}
// ends: "()", "(]", "[)" or "[]".
inline CLI::Validator interval(double lo, double hi, const char* ends) {
  const bool open_lo = ends[0] == '(', open_hi = ends[1] == ')';
  return number_check(
      [=](double x) { return (open_lo ? x > lo : x >= lo) && (open_hi ? x < hi : x <= hi); },
      std::string("must be in ") + ends[0] + format_number(lo) + ", " + format_number(hi) + ends[1]);
}
// `check` applied to the value as a float option holds it (rounded to float), so that a value
// the check passes is one the float keeps in bounds: --gamma 0.99999999 is 1 as a float.
inline CLI::Validator as_float(CLI::Validator check) {
  return CLI::Validator(
      [check](std::string& s) -> std::string {
        const std::optional<double> x = number_in(s);
        if (!x || !std::isfinite(static_cast<float>(*x))) return check(s);
        std::string rounded = format_number(static_cast<float>(*x), 9);
        std::string error = check(rounded);
        if (error.empty()) return "";
        const std::size_t got = error.rfind(", got ");
        if (got != std::string::npos) error.resize(got);
        return error + ", got " + s + (rounded == s ? "" : " (" + rounded + " as a float)");
      },
      "");
}

// A text option of lo..hi characters.
inline CLI::Validator text_length(std::size_t lo, std::size_t hi) {
  return CLI::Validator(
      [lo, hi](std::string& s) -> std::string {
        if (s.size() >= lo && s.size() <= hi) return "";
        return "must have " + std::to_string(lo) + " to " + std::to_string(hi) + " characters, got " +
               std::to_string(s.size());
      },
      "");
}

// nullopt: parsed, go on. Otherwise the exit status main returns.
inline std::optional<int> parse_command_line(CLI::App& app, int argc, char** argv, const char* who) {
  app.allow_config_extras(CLI::config_extras_mode::error);
  if (app.get_version_ptr() == nullptr) app.set_version_flag("--version", std::string(who) + " " + kVersion);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == static_cast<int>(CLI::ExitCodes::Success)) return app.exit(e);
    std::fprintf(stderr, "%s: %s\n", who, e.what());
    return 2;
  }
  return std::nullopt;
}

// Every option of `app` (a parsed command), by name, but --help, --version, --config and those in
// `skip`: a flag "true"/"false", an option its values given or its default (a list's values
// joined by spaces either way). Sorted by name.
inline std::vector<RunOption> run_options_of(const CLI::App& app, const std::set<std::string>& skip) {
  std::vector<RunOption> out;
  for (const CLI::Option* o : app.get_options()) {
    const std::string n = o->get_name();
    if (n == "--help" || n == "--version" || n == "--config" || skip.count(n) > 0) continue;
    RunOption r{n, "", o->count() > 0};
    if (o->get_expected_min() == 0) {
      r.value = r.given ? "true" : "false";
    } else if (r.given) {
      for (const std::string& v : o->results()) r.value += (r.value.empty() ? "" : " ") + canonical_value(v);
    } else {
      std::string d = o->get_default_str();
      if (d.size() >= 2 && d.front() == '[' && d.back() == ']') {  // a list's default, "[256,256]"
        for (std::size_t a = 1; a < d.size() - 1;) {
          const std::size_t b = std::min(d.find(',', a), d.size() - 1);
          r.value += (r.value.empty() ? "" : " ") + canonical_value(d.substr(a, b - a));
          a = b + 1;
        }
      } else {
        r.value = canonical_value(d);
      }
    }
    out.push_back(r);
  }
  std::sort(out.begin(), out.end(), [](const auto& x, const auto& y) { return x.name < y.name; });
  return out;
}

}  // namespace rdip
