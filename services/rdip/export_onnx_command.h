// `rdip export-onnx POLICY OUT.onnx`: the exported policy (.rdpol) as an ONNX model
// (libs/policy/onnx.h), read back and checked against the policy on random observations.
#pragma once

#include <CLI/CLI.hpp>

namespace rdip::cli {

void add_export_onnx_command(CLI::App& app, int& exit_code);

}  // namespace rdip::cli
