// The command-line parse every service's main begins with (STYLE.md: the same small skeleton):
// --help (and --version, where the app sets one) prints and exits 0; any parse error is one line "WHO: message" on stderr
// and exit status 2, before anything starts. A --config file (set_config) is held to the same
// rule: a key that is no option (a misspelling) is an error, not ignored. Header-only, for
// binaries that use CLI11.
#pragma once

#include <CLI/CLI.hpp>

#include <cstdio>
#include <optional>
#include <string>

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

}  // namespace rdip
