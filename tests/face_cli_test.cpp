// The face (issue 25 item 2): `rdip --help` lists the user's and the rig's commands and nothing
// else; the research tools are `rdip-lab`'s, and `rdip demos` (distill, finetune) says so in one
// line with exit status 2 instead of running. The real binaries.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "test_util/run_command.h"

namespace rdip {
namespace {

using test::CommandResult;
using test::run_command;

// The subcommand names of a CLI11 --help ("Subcommands:" then "  name   description").
std::vector<std::string> subcommands(const std::string& help) {
  std::vector<std::string> names;
  const auto at = help.find("Subcommands:");
  if (at == std::string::npos) return names;
  std::size_t line = help.find('\n', at);
  while (line != std::string::npos && line + 1 < help.size()) {
    const std::size_t next = help.find('\n', line + 1);
    const std::string text = help.substr(line + 1, next == std::string::npos ? std::string::npos : next - line - 1);
    line = next;
    if (text.empty() || text[0] != ' ') break;
    const auto b = text.find_first_not_of(' ');
    if (b == std::string::npos) continue;
    names.push_back(text.substr(b, text.find(' ', b) - b));
  }
  std::sort(names.begin(), names.end());
  return names;
}

TEST(Face, RdipListsTheUsersAndTheRigsCommands) {
  const CommandResult r = run_command({RDIP_BIN, "--help"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<std::string> want = {"evaluate", "export-onnx", "identify", "make-policy", "monitor", "record",
                                         "security",  "sim",        "train",    "validate"};
  EXPECT_EQ(subcommands(r.out), want) << r.out;
}

TEST(Face, TheResearchToolsAreOnTheBench) {
  const CommandResult r = run_command({RDIP_LAB_BIN, "--help"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(subcommands(r.out), (std::vector<std::string>{"demos", "distill", "finetune"})) << r.out;
  const CommandResult v = run_command({RDIP_LAB_BIN, "--version"});
  EXPECT_EQ(v.exit_code, 0);
  EXPECT_EQ(v.out.rfind("rdip-lab ", 0), 0u) << v.out;
  const CommandResult none = run_command({RDIP_LAB_BIN});
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_EQ(none.err, "rdip-lab: give a subcommand (see rdip-lab --help)\n");
}

TEST(Face, AMovedCommandPointsToTheBench) {
  for (const std::string name : {"demos", "distill", "finetune"}) {
    for (const std::vector<std::string>& more :
         {std::vector<std::string>{}, {"policies/rdip.rdpol", "--out", "/nonexistent/x"}, {"--help"}}) {
      std::vector<std::string> argv = {RDIP_BIN, name};
      argv.insert(argv.end(), more.begin(), more.end());
      const CommandResult r = run_command(argv);
      EXPECT_EQ(r.exit_code, 2) << name;
      EXPECT_EQ(r.out, "") << name;
      EXPECT_EQ(r.err, "rdip " + name + ": moved to the research bench: run `rdip-lab " + name +
                           " ...` (docs/research_tools.md)\n");
    }
  }
}

}  // namespace
}  // namespace rdip
