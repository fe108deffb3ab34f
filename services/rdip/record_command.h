// `rdip record`: records the hardware bridge's State stream (every sample, 1 kHz) with the latest
// Command to a recording file (libs/sysid/recording.h, docs/sysid.md); with --excite it also
// drives the rig through an excitation program (libs/sysid/excitation.h): ACTIVATE, one Command
// per State, DEACTIVATE.
#pragma once

#include <CLI/CLI.hpp>

namespace rdip::cli {

void add_record_command(CLI::App& app, int& exit_code);

}  // namespace rdip::cli
