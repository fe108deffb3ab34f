// Runs a program as end-to-end tests need it: the real binary, no shell in between (arguments
// are passed as they are), stdin from /dev/null, stdout and stderr captured separately.
// Blocks until the program exits; a hung program is left to ctest's timeout.
#pragma once

#include <chrono>
#include <functional>
#include <string>
#include <vector>

namespace rdip::test {

struct CommandResult {
  int exit_code = -1;  // the exit status, or 128 + N when killed by signal N (as shells report)
  std::string out;     // everything written to stdout
  std::string err;     // everything written to stderr
};

// argv[0] is the program's path. A program that cannot be started gives exit code 127 and the
// reason in `err`.
CommandResult run_command(const std::vector<std::string>& argv);

// Polls `done` every `poll` until it holds or `limit` has passed; then one last look.
bool eventually(const std::function<bool()>& done, std::chrono::milliseconds limit,
                std::chrono::milliseconds poll = std::chrono::milliseconds(200));

// The whole of the file at `path`, as bytes ("" when it cannot be read).
std::string read_file(const std::string& path);

// The lines of `text` without their '\n' (a last line without one counts too).
std::vector<std::string> split_lines(const std::string& text);

// Every row of the CSV `text` with its field number `column` (0 first) left out, each row ending
// in ',' and '\n': for comparing two runs' tables but for a column they differ in (wall time).
std::string without_column(const std::string& text, std::size_t column);

}  // namespace rdip::test
