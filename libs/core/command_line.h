// The command-line parse every service's main begins with (STYLE.md: the same small skeleton):
// --help (and --version, where the app sets one) prints and exits 0; any parse error is one line "WHO: message" on stderr
// and exit status 2, before anything starts. A --config file (set_config) is held to the same
// rule: a key that is no option (a misspelling) is an error, not ignored. Header-only, for
// binaries that use CLI11.
#pragma once

#include <CLI/CLI.hpp>

#include <cstdio>
#include <algorithm>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/run_options.h"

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

// nullopt: parsed, go on. Otherwise the exit status main returns.
inline std::optional<int> parse_command_line(CLI::App& app, int argc, char** argv, const char* who) {
  app.allow_config_extras(CLI::config_extras_mode::error);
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
