// Bounds before allocation (issue 27): every option that sets a size refuses an absurd value
// with exit 2 and one line naming the option and its bound, before anything is allocated (before,
// `rdip sim --duration 1e12` ended in std::bad_alloc, exit 134). The real binary; no run starts.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "test_util/run_command.h"

namespace rdip {
namespace {

namespace fs = std::filesystem;
using test::run_command;

struct Case {
  std::vector<std::string> args;  // after the binary
  std::string says;               // in the one line on stderr
};

void expect_refused(const std::vector<Case>& cases, const std::string& binary = RDIP_BIN) {
  for (const auto& c : cases) {
    std::vector<std::string> argv = {binary};
    argv.insert(argv.end(), c.args.begin(), c.args.end());
    const auto r = run_command(argv);
    std::string line;
    for (const auto& a : c.args) line += a + " ";
    EXPECT_EQ(r.exit_code, 2) << line << "\n" << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << line << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << line << "\n" << r.err;
  }
}

TEST(SizeBounds, TrainingSizesAreBounded) {
  const std::string dir = testing::TempDir() + "size_bounds_buffer_train";
  fs::remove_all(dir);
  const std::vector<std::string> local = {"train", "--local", "--run-dir", dir};
  auto with = [&](std::vector<std::string> more) {
    std::vector<std::string> a = local;
    a.insert(a.end(), more.begin(), more.end());
    return a;
  };
  std::string fifteen;
  for (int i = 0; i < 15; ++i) fifteen += std::string(i ? "," : "") + "8";
  expect_refused({
      {with({"--buffer", "1e12"}), "--buffer: must be in [1, 268435456], got 1e12"},
      {with({"--envs", "1000000"}), "--envs: must be in [1, 4096], got 1000000"},
      {with({"--batch", "1000000000"}), "--batch: must be in [1, 65536], got 1000000000"},
      {with({"--actor-hidden", "256,100000000"}), "--actor-hidden: must be in [1, 4096], got 100000000"},
      {with({"--critic-hidden", "100000"}), "--critic-hidden: must be in [1, 4096], got 100000"},
      {with({"--critic-hidden", fifteen}), "--critic-hidden: at most 14 layers, got 15"},
      {with({"--critics", "1000000"}), "--critics: must be in [1, 64], got 1000000"},
      {with({"--quantiles", "1000000"}), "--quantiles: must be in [1, 1024], got 1000000"},
      {{"train", "--workers", "1000000", "--run-dir", dir}, "--workers must be in [1, 256], got 1000000"},
  });
  EXPECT_FALSE(fs::exists(dir)) << "a refused run wrote its directory";
}

TEST(SizeBounds, SimulationRecordingAndEvaluationLengthsAreBounded) {
  const std::string policy = RDIP_SOURCE_DIR "/policies/rdip.rdpol";
  const std::string out = testing::TempDir() + "size_bounds_buffer_out";
  expect_refused({
      {{"sim", "--u", "0", "--duration", "1e12"}, "--duration"},
      {{"sim", "--u", "0", "--duration", "1e9"}, "--duration"},
      {{"record", "--out", out + ".csv", "--duration", "1e12"}, "--duration must be in (0, 86400]"},
      {{"evaluate", policy, "--trials", "1e9"}, "--trials: must be in [1, 100000], got 1e9"},
      {{"evaluate", policy, "--reward-episodes", "10000000"}, "--reward-episodes: must be in [1, 100000], got 10000000"},
      {{"evaluate", policy, "--plan", "--plan-samples", "1e9"}, "--plan-samples: must be in [2, 65536], got 1e9"},
      {{"evaluate", policy, "--plan", "--plan-horizon", "1e9"}, "--plan-horizon: must be in [1, 10000], got 1e9"},
      {{"evaluate", policy, "--plan", "--plan-iterations", "1e9"}, "--plan-iterations: must be in [1, 1000], got 1e9"},
      {{"evaluate", policy, "--plan", "--plan-threads", "100000"}, "--plan-threads: must be in [1, 256], got 100000"},
  });
  expect_refused({
      {{"demos", policy, "--out", out + ".demos", "--samples", "1e9"}, "--samples: must be in [2, 65536], got 1e9"},
      {{"demos", policy, "--out", out + ".demos", "--horizon", "1e9"}, "--horizon: must be in [1, 10000], got 1e9"},
      {{"finetune", policy, "--out", out + ".rdpol", "--pairs", "2000000000"}, "--pairs: must be in [1, 1024], got 2000000000"},
  }, RDIP_LAB_BIN);
  EXPECT_FALSE(fs::exists(out + ".csv"));
  EXPECT_FALSE(fs::exists(out + ".demos"));
  EXPECT_FALSE(fs::exists(out + ".rdpol"));
}

}  // namespace
}  // namespace rdip
