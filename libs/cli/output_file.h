// Where a subcommand writes its result: standard output, or a file that only ever appears whole.
#pragma once

#include <cstdio>
#include <functional>
#include <string>
#include <vector>

#include "core/result.h"

namespace rdip::cli {

// Calls `write` on standard output when `path` is empty. Otherwise `write` fills
// "<path>.tmp-<pid>" beside `path`, which is then renamed over it: a write that fails never
// leaves half a file nor clobbers a good one (the temporary is removed on every error), and a
// run that fails before calling this never touches `path`. Errors name `path` and the reason.
Status write_output(const std::string& path, const std::function<void(std::FILE*)>& write);

// An error when the output `out` (named `option`, e.g. "--out") is the same file as one of the
// `inputs` the command reads (a run would replace what it reads); empty names are skipped.
Status output_is_not_an_input(const std::string& out, const std::string& option, const std::vector<std::string>& inputs);

}  // namespace rdip::cli
