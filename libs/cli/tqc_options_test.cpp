// cli/tqc_options.h: tqc_argv writes exactly what add_tqc_options reads back, field by field, for
// the defaults and for options that differ from them in every field the flags carry; and a bad
// value is refused naming the flag.
#include "cli/tqc_options.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "cli/tqc_options_test_util.h"
#include "test_util/parse_refused.h"

namespace rdip::cli {
namespace {

// Parses `argv` (flags only) with the TQC options alone.
tqc::TqcOptions parsed(const std::vector<std::string>& argv) {
  tqc::TqcOptions o;
  CLI::App app;
  add_tqc_options(app, o);
  std::vector<std::string> reversed(argv.rbegin(), argv.rend());  // CLI11 parses a reversed vector
  app.parse(reversed);
  return o;
}

using test::changed_tqc_options;
using test::expect_same_tqc_options;

TEST(TqcOptions, TheArgvIsReadBackFieldByField) {
  expect_same_tqc_options(parsed(tqc_argv(tqc::TqcOptions{})), tqc::TqcOptions{});
  const tqc::TqcOptions o = changed_tqc_options();
  expect_same_tqc_options(parsed(tqc_argv(o)), o);
  // The flags written only where they differ from the default, each alone.
  tqc::TqcOptions only_actor_lr;
  only_actor_lr.actor_lr = 1e-5f;
  expect_same_tqc_options(parsed(tqc_argv(only_actor_lr)), only_actor_lr);
  tqc::TqcOptions only_entropy;
  only_entropy.target_entropy_auto = false;
  only_entropy.target_entropy = 0.5f;
  expect_same_tqc_options(parsed(tqc_argv(only_entropy)), only_entropy);
}

// The default argv names only what a run before --actor-lr, --initial-alpha, --fixed-alpha and
// --target-entropy reached the learner with (learner.args of such a run must still match).
TEST(TqcOptions, TheDefaultsWriteNoNewerFlag) {
  const auto argv = tqc_argv(tqc::TqcOptions{});
  for (const char* newer : {"--actor-lr", "--initial-alpha", "--fixed-alpha", "--target-entropy"})
    EXPECT_EQ(std::count(argv.begin(), argv.end(), newer), 0) << newer;
  const auto changed_argv = tqc_argv(changed_tqc_options());
  for (const char* newer : {"--actor-lr", "--initial-alpha", "--fixed-alpha", "--target-entropy"})
    EXPECT_EQ(std::count(changed_argv.begin(), changed_argv.end(), newer), 1) << newer;
}

TEST(TqcOptions, ABadValueNamesTheFlag) {
  rdip::test::expect_parse_refused([](const std::vector<std::string>& argv) { parsed(argv); }, {
                                {{"--batch", "0"}, "--batch"},
                                {{"--lr", "-1"}, "--lr"},
                                {{"--target-entropy", "low"}, "--target-entropy: must be a number or auto, got 'low'"},
                                {{"--critic-hidden", "100000"}, "--critic-hidden"}});
}

}  // namespace
}  // namespace rdip::cli
