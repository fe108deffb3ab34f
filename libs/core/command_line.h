// The command-line parse every service's main begins with (STYLE.md: the same small skeleton):
// --help and --version print and exit 0; any parse error is one line "WHO: message" on stderr
// and exit status 2, before anything starts. Header-only, for binaries that use CLI11.
#pragma once

#include <CLI/CLI.hpp>

#include <cstdio>
#include <optional>

namespace rdip {

// nullopt: parsed, go on. Otherwise the exit status main returns.
inline std::optional<int> parse_command_line(CLI::App& app, int argc, char** argv, const char* who) {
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
