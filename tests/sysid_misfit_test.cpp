// Identification that knows when it cannot fit (issue 26): recordings of a plant whose lengths are
// off Table 2 (L1 +7 %, R1 -4 %, r1 -3 %, r2 +10 %, besides the masses, pendulum lengths and
// inertias of sysid_identify_test's plant). Made by the in-process virtual rig (encoders at
// 8192 / 4096 counts with noise); note that the rig integrates the model's own Eq. (6) code, so
// these recordings are not independent of the fit's model, only of its parameters.
// The recipe that gives only M1, M2, l1, l2 leaves L1, R1, r1, r2 at Table 2: the tool must say
// so and warn that the model does not fit (exit 4 with --strict). With every length given, or
// with --fit-lengths, the held-out error must be within 3x that of the true parameters, or the
// tool warns.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include "sysid/dataset.h"
#include "sysid/validation.h"
#include "sysid_virtual_recording.h"
#include "test_util/run_command.h"

namespace rdip::test {
namespace {

namespace fs = std::filesystem;

constexpr const char* kSwing = "free-swing amplitude=8 pulse=0.1 rest=4 repeats=3";
constexpr const char* kSine = "sine amplitude=10 frequency=1 duration=2 rest=3";    // held out
constexpr const char* kDrive = "sine amplitude=12 frequency=0.75 duration=4 rest=3";  // the arm moving

model::Params plant() {
  model::Params p;
  p.M1 *= 1.05, p.M2 *= 0.95, p.l1 *= 1.04, p.l2 *= 0.97;
  p.Ixx1 *= 1.15, p.Iyy1 *= 1.10, p.Izz1 *= 0.90, p.Ixz1 *= 1.20;
  p.Ixx2 *= 0.85, p.Iyy2 *= 0.90, p.Izz2 *= 1.08, p.Ixz2 *= 0.80;
  p.c1 *= 1.20, p.c2 *= 0.80;
  p.L1 *= 1.07, p.R1 *= 0.96, p.r1 *= 0.97, p.r2 *= 1.10;
  return p;
}

sysid::Recording recording(const char* spec, std::uint64_t seed) { return virtual_recording(plant(), spec, seed); }

struct Files {
  // One per process: ctest runs each test in its own, possibly at once.
  fs::path dir = fs::temp_directory_path() / ("rdip_fidelity_sysid_misfit_" + std::to_string(::getpid()));
  Files() {
    fs::remove_all(dir);
    fs::create_directories(dir);
    EXPECT_TRUE(sysid::write_csv(recording(kSwing, 11), path("swing.csv")));
    EXPECT_TRUE(sysid::write_csv(recording(kSine, 12), path("sine.csv")));
    EXPECT_TRUE(sysid::write_csv(recording(kDrive, 13), path("drive.csv")));
  }
  ~Files() {
    if (!std::getenv("RDIP_KEEP_TEST_FILES")) fs::remove_all(dir);
  }
  std::string path(const std::string& name) const { return (dir / name).string(); }
};

const Files& files() {
  static const Files f;
  return f;
}

std::vector<std::string> sets(std::initializer_list<const char*> names) {
  std::vector<std::string> out;
  const model::Params p = plant();
  for (const char* n : names) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%s=%.6g", n, p.*(model::find_field(n)->member));
    out.push_back("--set"), out.push_back(buf);
  }
  return out;
}

CommandResult identify(const std::string& name, std::vector<std::string> extra, bool drive = false) {
  std::vector<std::string> args{RDIP_BIN, "identify", files().path("swing.csv"), "--out", files().path(name + ".yaml"),
                                "--report", files().path(name + ".json")};
  if (drive) args.push_back(files().path("drive.csv"));
  args.insert(args.end(), extra.begin(), extra.end());
  auto r = run_command(args);
  std::printf("--- %s\n%s%s", name.c_str(), r.out.c_str(), r.err.c_str());
  return r;
}

std::string read(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), {}};
}

// Open-loop rms error on the held-out sine (alpha, beta) of a parameter set.
std::pair<double, double> held_out(const model::Params& p) {
  auto rec = sysid::read_csv(files().path("sine.csv"));
  EXPECT_TRUE(rec) << rec.message();
  auto d = sysid::make_dataset(*rec, "sine");
  EXPECT_TRUE(d) << d.message();
  auto v = sysid::validate_model(*d, p);
  EXPECT_TRUE(v) << v.message();
  return {v->open_loop.rms_alpha, v->open_loop.rms_beta};
}

std::pair<double, double> held_out(const std::string& yaml) {
  auto p = model::load_params_yaml(yaml);
  EXPECT_TRUE(p) << p.message();
  return held_out(*p);
}

TEST(SysidMisfit, RecipeWithoutTheLengthsSaysWhatIsHeldAndWarns) {
  const auto r = identify("masses_l", sets({"M1", "M2", "l1", "l2"}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.find("M, l and L1 given"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("with M1 given, M2 given, l1 given, l2 given, L1 at Table 2:"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("given: M1, M2, l1, l2\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("held at Table 2: L1, R1, r1, r2\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("WARNING: the model does not fit the data"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("warning: the model does not fit"), std::string::npos) << r.err;
  const std::string json = read(files().path("masses_l.json"));
  EXPECT_NE(json.find("\"model_fits\": false"), std::string::npos) << json;
  EXPECT_NE(json.find("\"held\": [\"L1\", \"R1\", \"r1\", \"r2\"]"), std::string::npos) << json;
  EXPECT_EQ(json.find("\"determined\": true"), std::string::npos) << json;  // nothing "determined" by a misfit
  const auto [a, b] = held_out(files().path("masses_l.yaml"));
  const auto [ta, tb] = held_out(plant());
  std::printf("held-out rms: fit %.3g/%.3g mrad, true parameters %.3g/%.3g mrad\n", 1e3 * a, 1e3 * b, 1e3 * ta, 1e3 * tb);

  // --strict: exit 4, the report written, an existing --out kept.
  { std::ofstream(files().path("kept.yaml")) << "M1: 0.2\n"; }
  std::vector<std::string> strict = sets({"M1", "M2", "l1", "l2"});
  strict.push_back("--strict");
  auto s = run_command({RDIP_BIN, "identify", files().path("swing.csv"), "--out", files().path("kept.yaml"), "--report",
                        files().path("strict.json"), strict[0], strict[1], strict[2], strict[3], strict[4], strict[5],
                        strict[6], strict[7], "--strict"});
  EXPECT_EQ(s.exit_code, 4) << s.err << s.out;
  EXPECT_EQ(read(files().path("kept.yaml")), "M1: 0.2\n");
  EXPECT_NE(read(files().path("strict.json")).find("\"output\": null"), std::string::npos);
}

TEST(SysidMisfit, EveryLengthGivenFitsAndPredictsTheHeldOutRecording) {
  std::vector<std::string> a = sets({"M1", "M2", "l1", "l2", "L1", "R1", "r1", "r2"});
  a.push_back("--strict");
  const auto r = identify("all_given", a, true);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.find("WARNING"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("held at Table 2: none\n"), std::string::npos) << r.out;
  const auto [ea, eb] = held_out(files().path("all_given.yaml"));
  const auto [ta, tb] = held_out(plant());
  std::printf("held-out rms: fit %.3g/%.3g mrad, true parameters %.3g/%.3g mrad\n", 1e3 * ea, 1e3 * eb, 1e3 * ta, 1e3 * tb);
  EXPECT_LE(ea, 3 * ta);
  EXPECT_LE(eb, 3 * tb);
}

TEST(SysidMisfit, FitLengthsFitsOrWarns) {
  std::vector<std::string> a = sets({"M1", "M2"});
  a.push_back("--fit-lengths");
  const auto r = identify("fit_lengths", a, true);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("fitted: Ixx1, Ixx2, Iyy1, Iyy2, Izz1, Izz2, Ixz1, Ixz2, l1, l2, L1, R1, r1, r2, c1, c2\n"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("L1 at Table 2 (fitted next)"), std::string::npos) << r.out;
  const bool warned = r.out.find("WARNING: the model does not fit") != std::string::npos;
  const auto [ea, eb] = held_out(files().path("fit_lengths.yaml"));
  const auto [ta, tb] = held_out(plant());
  std::printf("held-out rms: fit %.3g/%.3g mrad, true parameters %.3g/%.3g mrad, warned %d\n", 1e3 * ea, 1e3 * eb,
              1e3 * ta, 1e3 * tb, warned);
  EXPECT_TRUE(warned || (ea <= 3 * ta && eb <= 3 * tb));
}

}  // namespace
}  // namespace rdip::test
