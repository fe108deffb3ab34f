// For the tables of bad input: the command is refused as its command line is read, with exit
// status 2 and one line on stderr; expect_refused_naming: naming the flag as typed ("--flag: ")
// and the value ("got VALUE").
#pragma once

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "test_util/run_command.h"

namespace rdip::test {

// The command is refused as bad input: exit status 2 and one line on stderr that contains `says`.
// Returns what it printed, for more checks.
inline CommandResult expect_refused(const std::vector<std::string>& argv, const std::string& says) {
  CommandResult r = run_command(argv);
  EXPECT_EQ(r.exit_code, 2) << argv[0] << " (expected to refuse, saying \"" << says << "\"): " << r.err;
  EXPECT_NE(r.err.find(says), std::string::npos) << r.err;
  EXPECT_EQ(split_lines(r.err).size(), 1u) << r.err;
  return r;
}

inline void expect_refused_naming(const std::vector<std::string>& argv, const std::string& flag,
                                  const std::string& value) {
  const CommandResult r = expect_refused(argv, flag + ": ");
  EXPECT_NE(r.err.find("got " + value), std::string::npos) << r.err;
}

}  // namespace rdip::test
