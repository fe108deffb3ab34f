// `rdip security init DIR --roles ...`, `rdip security renew DIR --roles ...` and
// `rdip security check DIR`: the real-time plane's DDS-Security files (libs/security/files.h,
// docs/security.md).
#pragma once

#include <CLI/CLI.hpp>

namespace rdip::cli {

void add_security_command(CLI::App& app, int& exit_code);

}  // namespace rdip::cli
