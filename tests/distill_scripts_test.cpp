// The distillation recipes (scripts/distill_*.sh, scripts/finetune_*.sh, scripts/distill_lib.sh)
// run against stubs of `rdip` and `rdip-lab` that record their calls (each refusing the other's
// commands, as the real ones do): the chain that made the shipped policy
// (distill_hold, then distill_polish 3, distill_path, distill_fresh 2, finetune_es and
// finetune_shac) makes
// exactly the calls of tests/golden/distill_calls.txt, so a change to a recipe's commands, seeds
// or order of rounds cannot go unnoticed; and the recipes' bad input and failures give their
// messages and statuses. The real commands take ~75 min on two cores; the stub well under a second.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "test_util/run_command.h"

namespace rdip {
namespace {

namespace fs = std::filesystem;
using test::CommandResult;
using test::read_file;
using test::run_command;
using test::split_lines;

// Logs "DIR :: ARGS" to T/calls.log (the stub's root written as T, the repository as REPO),
// writes --out, and fails with status 3 when --seed is STUB_FAIL_SEED; as rdip it refuses the
// research tools (rdip-lab's) with status 2, as rdip-lab everything else.
constexpr const char* kStub = R"(#!/usr/bin/env bash
case "$(basename "$0") $1" in
  "rdip demos" | "rdip distill" | "rdip finetune") echo "stub: rdip $1 is rdip-lab's" >&2; exit 2 ;;
  "rdip-lab demos" | "rdip-lab distill" | "rdip-lab finetune" | "rdip "*) ;;
  *) echo "stub: rdip-lab has no $1" >&2; exit 2 ;;
esac
out= seed=
args=("$@")
for ((i = 0; i < ${#args[@]}; i++)); do
  [[ ${args[i]} == --out ]] && out=${args[i+1]}
  [[ ${args[i]} == --seed ]] && seed=${args[i+1]}
done
line="$PWD :: $*"
line=${line//$STUB_ROOT/T}
echo "${line//$STUB_REPO/REPO}" >> "$STUB_ROOT/calls.log"
[[ -n $seed && $seed == "${STUB_FAIL_SEED:-}" ]] && { echo "stub: failing on seed $seed" >&2; exit 3; }
[[ -n $out ]] && echo stub > "$out"
echo "stub: $1 done"
[[ $1 == evaluate ]] && echo "worst transition 1.00, worst hold 1.00" && echo "mean episode reward: 1.0"
exit 0
)";

constexpr const char* kGoldenHeader =
    "# The calls of scripts/distill_hold.sh, distill_polish.sh 3, distill_path.sh, distill_fresh.sh 2,\n"
    "# finetune_es.sh and finetune_shac.sh from scratch (T: the work root, REPO: the repository), sorted:\n"
    "# tests/distill_scripts_test.cpp checks the recipes against them. Regenerate on purpose only:\n"
    "# RDIP_UPDATE_GOLDEN=1 build/tests/distill_scripts_test --gtest_filter='*Golden*', then review\n"
    "# the diff.\n";

class DistillScripts : public testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::path(testing::TempDir()) /
            ("distill_scripts_" + std::string(testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(root_);
    for (const char* bin : {"build/services/rdip/rdip", "build/services/rdip_lab/rdip-lab"}) {
      const fs::path stub = root_ / bin;
      fs::create_directories(stub.parent_path());
      std::ofstream(stub) << kStub;
      fs::permissions(stub, fs::perms::owner_all, fs::perm_options::add);
    }
  }

  // Runs scripts/NAME.sh ARGS with the stub as the build.
  CommandResult script(const std::string& name, const std::vector<std::string>& args,
                       const std::string& fail_seed = "", const std::string& build = "build") const {
    std::vector<std::string> argv{"/usr/bin/env", "STUB_ROOT=" + root_.string(), "STUB_REPO=" RDIP_SOURCE_DIR,
                                  "STUB_FAIL_SEED=" + fail_seed, "RDIP_BUILD_DIR=" + (root_ / build).string(),
                                  "bash", std::string(RDIP_SOURCE_DIR) + "/scripts/" + name + ".sh"};
    argv.insert(argv.end(), args.begin(), args.end());
    return run_command(argv);
  }

  // A path under the stub's root.
  std::string at(const std::string& relative) const { return (root_ / relative).string(); }

  std::vector<std::string> calls() const { return split_lines(read_file(root_ / "calls.log")); }

  fs::path root_;
};

// The shipped policy's chain, from scratch: the same calls as the golden list (sorted: the two
// labelling processes of a round race for the log). distill_polish starts distill_hold itself
// where its directory is missing. Each step writes its student.
TEST_F(DistillScripts, TheShippedChainMakesTheGoldenCalls) {
  const auto polish = script("distill_polish", {"3", at("hold"), at("polish")});
  ASSERT_EQ(polish.exit_code, 0) << polish.err;
  EXPECT_NE(polish.out.find("student.rdpol = r3.rdpol"), std::string::npos) << polish.out;
  EXPECT_TRUE(fs::exists(root_ / "hold/student.rdpol"));  // the nested distill_hold.sh
  const auto path = script("distill_path", {at("hold"), at("polish"), at("path")});
  ASSERT_EQ(path.exit_code, 0) << path.err;
  const auto fresh = script("distill_fresh", {"2", at("path"), at("fresh")});
  ASSERT_EQ(fresh.exit_code, 0) << fresh.err;
  EXPECT_NE(fresh.out.find("student.rdpol = G2.rdpol"), std::string::npos) << fresh.out;
  EXPECT_EQ(read_file(root_ / "fresh/student.rdpol"), "stub\n");
  const auto es = script("finetune_es", {at("es")});
  ASSERT_EQ(es.exit_code, 0) << es.err;
  EXPECT_NE(es.out.find("student.rdpol = s2.rdpol"), std::string::npos) << es.out;
  const auto shac = script("finetune_shac", {at("shac"), at("es/student.rdpol")});
  ASSERT_EQ(shac.exit_code, 0) << shac.err;
  EXPECT_NE(shac.out.find("student.rdpol = h3.rdpol"), std::string::npos) << shac.out;
  // A labelling round prints both processes' logs.
  EXPECT_NE(fresh.out.find("stub: demos done\nstub: demos done\nstub: distill done"), std::string::npos) << fresh.out;

  auto made = calls();
  std::sort(made.begin(), made.end());
  const fs::path golden_path = fs::path(RDIP_SOURCE_DIR) / "tests/golden/distill_calls.txt";
  if (std::getenv("RDIP_UPDATE_GOLDEN") != nullptr) {
    std::ofstream out(golden_path);
    out << kGoldenHeader;
    for (const auto& c : made) out << c << "\n";
  }
  std::vector<std::string> golden;
  for (const auto& line : split_lines(read_file(golden_path))) {
    if (!line.empty() && line[0] != '#') golden.push_back(line);
  }
  std::sort(golden.begin(), golden.end());
  ASSERT_FALSE(golden.empty());
  EXPECT_EQ(made, golden) << "the recipes' calls changed: if on purpose, regenerate " << golden_path
                          << " (its header says how) and re-run the recipes";
}

TEST_F(DistillScripts, BadInputAndMissingPiecesAreRefused) {
  const auto rounds = script("distill_fresh", {"3"});
  EXPECT_EQ(rounds.exit_code, 2);
  EXPECT_EQ(rounds.err, "distill_fresh: ROUNDS must be 1 or 2\n");
  const auto extra = script("distill_path", {at("a"), at("b"), at("c"), at("d")});
  EXPECT_EQ(extra.exit_code, 2);
  EXPECT_EQ(extra.err, "distill_path: usage: distill_path.sh [HOLD_WORK] [POLISH_WORK] [WORK]\n");
  const auto unbuilt = script("distill_hold", {at("hold")}, "", "nowhere");
  EXPECT_EQ(unbuilt.exit_code, 1);
  EXPECT_NE(unbuilt.err.find("distill_hold: " + (root_ / "nowhere").string() +
                             "/services/rdip/rdip not found; build first (scripts/build.sh)"),
            std::string::npos)
      << unbuilt.err;
  const auto teacher = script("distill_catch", {"/nonexistent.rdpol", at("catch")});
  EXPECT_EQ(teacher.exit_code, 2);
  EXPECT_EQ(teacher.err, "distill_catch: cannot read the teacher '/nonexistent.rdpol'\n");
  const auto start = script("finetune_shac", {at("shac"), "/nonexistent.rdpol"});
  EXPECT_EQ(start.exit_code, 2);
  EXPECT_EQ(start.err, "finetune_shac: cannot read the start policy '/nonexistent.rdpol'\n");
  // A directory that exists without the finished run it should hold is not run into.
  fs::create_directories(root_ / "half_hold");
  const auto half = script("distill_polish", {"1", at("half_hold"), at("polish")});
  EXPECT_EQ(half.exit_code, 2);
  EXPECT_EQ(half.err, "distill_polish: " + (root_ / "half_hold").string() + " holds no finished distill_hold run\n");
  EXPECT_FALSE(fs::exists(root_ / "polish"));
  EXPECT_TRUE(calls().empty());  // none of these got as far as rdip
  // A run's directory is never written over.
  ASSERT_EQ(script("distill_hold", {at("hold")}).exit_code, 0);
  const auto again = script("distill_hold", {at("hold")});
  EXPECT_EQ(again.exit_code, 2);
  EXPECT_EQ(again.err, "distill_hold: " + (root_ / "hold").string() + " exists; give another WORK\n");
}

// One of a round's two labelling processes fails: the recipe waits for the other, names both
// logs, exits 1, and fits nothing.
TEST_F(DistillScripts, AFailedLabellingProcessStopsTheRound) {
  ASSERT_EQ(script("distill_hold", {at("hold")}).exit_code, 0);
  const auto r = script("distill_polish", {"1", at("hold"), at("polish")}, "9100001");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.err, "stub: failing on seed 9100001\ndistill_polish: labelling failed (exit status 3 and 0; see q1_1.log and q1_2.log)\n");
  EXPECT_TRUE(fs::exists(root_ / "polish/q1_2.bin"));  // the other process ran to its end
  const auto made = calls();
  EXPECT_EQ(std::count_if(made.begin(), made.end(), [](const std::string& c) { return c.find("T/polish :: distill") == 0; }), 0);
}

}  // namespace
}  // namespace rdip
