// The real-time plane's security options, shared by every service that joins it
// (hardware_bridge, controller, scenario_runner, virtual_rig, rdip record):
//   --security DIR   the folder `rdip security init` made (libs/security/files.h)
//   --identity ROLE  whose files in it to use (default: the service's own role)
//   --insecure       join without DDS-Security (the bridge demands it to run so)
// Parsed by CLI11 like any option; problem() says what is wrong with the combination.
#pragma once

#include <CLI/CLI.hpp>

#include <ctime>
#include <optional>
#include <string>

#include "security/files.h"

namespace rdip::cli {

struct SecurityOptions {
  std::string dir;
  std::string identity;
  bool insecure = false;
  bool identity_given = false;

  // Adds the options to `app`; this object must outlive the parse.
  void add_to(CLI::App& app, const std::string& default_identity) {
    identity = default_identity;
    app.add_option("--security", dir, "DDS-Security: the folder made by `rdip security init` (docs/security.md)");
    app.add_option("--identity", identity, "DDS-Security: the role whose certificate and permissions to use")
        ->capture_default_str()
        ->each([this](const std::string&) { identity_given = true; });
    app.add_flag("--insecure", insecure, "join the real-time plane without DDS-Security");
  }
  // Empty when the combination is fine; `required`: a run without --security needs --insecure.
  std::string problem(bool required) const {
    if (!dir.empty() && insecure) return "give --security DIR or --insecure, not both";
    if (required && dir.empty() && !insecure)
      return "refusing to run without DDS-Security: give --security DIR (made by `rdip security init`) or --insecure";
    if (dir.empty() && identity_given) return "--identity takes effect only with --security";
    return "";
  }
  // The participant's files, none for an insecure run.
  std::optional<security::SecurityFiles> files() const {
    if (dir.empty()) return std::nullopt;
    return security::SecurityFiles::in_folder(dir, identity);
  }
  // The files checked now: an error naming the first bad file (for a service to refuse to start).
  Status check() const {
    auto f = files();
    return f ? f->check(std::time(nullptr)) : Status::Ok();
  }
};

}  // namespace rdip::cli
