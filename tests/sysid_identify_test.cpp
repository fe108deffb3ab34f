// Identification from virtual-rig recordings (issue 6): the plant's parameters perturbed by up
// to 20 %, encoders quantised at the paper's resolutions (20000 / 8192 / 4096 counts) with count
// noise. Least squares, the bounded trajectory fit and the identifiability report recover what
// the data determines, and the fitted model reproduces a held-out recording; `rdip identify` and
// `rdip validate` do the same from files, and refuse bad data with clear errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>

#include "sysid/dataset.h"
#include "sysid/fit.h"
#include "sysid/identifiability.h"
#include "sysid/least_squares.h"
#include "sysid/validation.h"
#include "sysid_virtual_recording.h"
#include "test_util/refused.h"
#include "test_util/run_command.h"

namespace rdip::test {
namespace {

namespace fs = std::filesystem;

constexpr const char* kSwing = "free-swing amplitude=8 pulse=0.1 rest=4 repeats=3";
constexpr const char* kSine = "sine amplitude=10 frequency=1 duration=2 rest=3";

model::Params truth() {
  model::Params p;  // Table 2, then up to +-20 %
  p.M1 *= 1.05, p.M2 *= 0.95, p.l1 *= 1.04, p.l2 *= 0.97;
  p.Ixx1 *= 1.15, p.Iyy1 *= 1.10, p.Izz1 *= 0.90, p.Ixz1 *= 1.20;
  p.Ixx2 *= 0.85, p.Iyy2 *= 0.90, p.Izz2 *= 1.08, p.Ixz2 *= 0.80;
  p.c1 *= 1.20, p.c2 *= 0.80;
  return p;
}

// What the user measures with a scale and a ruler; everything else from Table 2 (CAD values).
model::Params measured(const model::Params& t) {
  model::Params p;
  p.M1 = t.M1, p.M2 = t.M2, p.l1 = t.l1, p.l2 = t.l2;
  return p;
}

sysid::Recording recording(const char* spec, std::uint64_t seed) { return virtual_recording(truth(), spec, seed); }

sysid::Dataset dataset(const char* spec, std::uint64_t seed) {
  auto d = sysid::make_dataset(recording(spec, seed), spec);
  EXPECT_TRUE(d) << d.message();
  return std::move(*d);
}

double rel(double a, double b) { return std::abs(a - b) / std::abs(b); }
double field(const model::Params& p, const std::string& name) { return p.*(model::find_field(name)->member); }

TEST(SysidIdentify, RecoversWhatTheDataDeterminesAndPredictsAHeldOutRecording) {
  const auto swing = dataset(kSwing, 1);
  const auto sine = dataset(kSine, 2);
  const model::Params t = truth();

  // Least squares (Eqs. 7-12): the moments of inertia; the damping is too small to show in 17 s
  // (the amplitude decays by ~0.2 %), and its standard error says so.
  auto ls = sysid::identify_least_squares({swing}, measured(t));
  ASSERT_TRUE(ls) << ls.message();
  EXPECT_LT(rel(ls->pendulum1.Ixx, t.Ixx1), 0.03) << ls->pendulum1.Ixx;
  EXPECT_LT(rel(ls->pendulum2.Ixx, t.Ixx2), 0.03) << ls->pendulum2.Ixx;
  EXPECT_LT(ls->pendulum1.condition, 10);
  EXPECT_LT(ls->pendulum1.residual_rms, 0.15 * ls->pendulum1.target_rms);
  EXPECT_GT(ls->pendulum1.zeta2_std, std::abs(t.c1 / (t.Ixx1 + t.M1 * t.l1 * t.l1 + t.M2 * t.L1 * t.L1)));

  // The trajectory fit from the least-squares and CAD values, within Table 1's bounds.
  auto fit = sysid::fit_trajectories({swing}, ls->params);
  ASSERT_TRUE(fit) << fit.message();
  EXPECT_LT(fit->error_final.rms_alpha, 0.3 * fit->error_start.rms_alpha);
  EXPECT_LT(fit->error_final.rms_alpha, 2e-3);  // quantisation: 0.77 mrad per count of alpha
  EXPECT_LT(fit->error_final.rms_beta, 3e-3);
  const auto& f = fit->fitted;
  EXPECT_LT(rel(f.Ixx1, t.Ixx1), 0.01) << f.Ixx1;
  EXPECT_LT(rel(f.Ixx2, t.Ixx2), 0.01) << f.Ixx2;
  EXPECT_LT(rel(f.Ixz1, t.Ixz1), 0.10) << f.Ixz1;
  EXPECT_LT(rel(f.Ixz2, t.Ixz2), 0.10) << f.Ixz2;
  // Only Iyy - Izz enters the model (h8, h9 of Eq. 3): that difference is recovered...
  EXPECT_LT(rel(model::coefficients(f).h8, model::coefficients(t).h8), 0.05);
  EXPECT_LT(rel(model::coefficients(f).h9, model::coefficients(t).h9), 0.05);

  // ...and the identifiability report says the data cannot split it.
  std::vector<std::string> names;
  std::vector<double> values;
  for (const auto& p : sysid::table1_free_parameters()) names.push_back(p.name), values.push_back(field(f, p.name));
  const auto rep = sysid::identifiability(fit->jacobian, fit->residuals, names, values, fit->scales,
                                          std::sqrt(2 * fit->cost_final / static_cast<double>(fit->residuals)));
  auto determined = [&](const std::string& n) {
    for (const auto& p : rep.parameters)
      if (p.name == n) return p.determined;
    ADD_FAILURE() << n;
    return false;
  };
  for (const char* n : {"Ixx1", "Ixx2", "Ixz1", "Ixz2"}) EXPECT_TRUE(determined(n)) << n;
  for (const char* n : {"Iyy1", "Izz1", "Iyy2", "Izz2", "c2"}) EXPECT_FALSE(determined(n)) << n;
  // Iyy + Izz at fixed Iyy - Izz, for each pendulum, lies in the span of the undetermined
  // directions (in the fit's units: parameter / its start value).
  auto undetermined_share = [&](const std::string& a, const std::string& b) {
    std::vector<double> v(names.size(), 0.0);
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == a || names[i] == b) v[i] = 1.0 / fit->scales[i];
    double norm = 0, projected = 0;
    for (double x : v) norm += x * x;
    for (const auto& d : rep.undetermined) {
      double dot = 0;
      for (std::size_t i = 0; i < v.size(); ++i) dot += d.vector[i] * v[i];
      projected += dot * dot;
    }
    return std::sqrt(projected / norm);
  };
  EXPECT_GT(undetermined_share("Iyy1", "Izz1"), 0.99);
  EXPECT_GT(undetermined_share("Iyy2", "Izz2"), 0.99);
  EXPECT_LT(undetermined_share("Ixx1", "Ixx1"), 0.01);  // and a determined one does not

  // The held-out sine recording (Fig. 3's experiment), open loop over 5.8 s.
  auto held = sysid::validate_model(sine, f);
  auto cad = sysid::validate_model(sine, measured(t));
  ASSERT_TRUE(held && cad);
  EXPECT_LT(held->open_loop.rms_alpha, 5e-3);
  EXPECT_LT(held->open_loop.rms_beta, 5e-3);
  EXPECT_GT(cad->open_loop.rms_beta, 5 * held->open_loop.rms_beta);  // Table 2 is 20 % off the plant
}

// --- the command line --------------------------------------------------------------------

struct Files {
  fs::path dir;
  explicit Files(const std::string& name) : dir(fs::temp_directory_path() / ("rdip_sysid_" + name)) {
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~Files() {
    if (!std::getenv("RDIP_KEEP_TEST_FILES")) fs::remove_all(dir);
  }
  std::string write(const std::string& name, const sysid::Recording& r) const {
    const auto p = (dir / name).string();
    EXPECT_TRUE(sysid::write_csv(r, p));
    return p;
  }
  std::string path(const std::string& name) const { return (dir / name).string(); }
};

std::vector<std::string> measured_sets() {
  const auto m = measured(truth());
  return {"--set", "M1=" + std::to_string(m.M1), "--set", "M2=" + std::to_string(m.M2), "--set",
          "l1=" + std::to_string(m.l1), "--set", "l2=" + std::to_string(m.l2)};
}

TEST(SysidIdentify, CommandLineIdentifiesWritesParamsAndValidates) {
  Files f("cli");
  const auto swing = f.write("swing.csv", recording(kSwing, 1));
  const auto sine = f.write("sine.csv", recording(kSine, 2));
  std::vector<std::string> args{RDIP_BIN, "identify", swing, "--out", f.path("fitted.yaml"), "--report", f.path("report.json")};
  for (const auto& s : measured_sets()) args.push_back(s);
  auto r = run_command(args);
  ASSERT_EQ(r.exit_code, 0) << r.err << r.out;
  std::printf("%s", r.out.c_str());  // the report, for the test log
  EXPECT_NE(r.out.find("Table 2"), std::string::npos) << r.out;  // the starting point is labelled
  EXPECT_NE(r.out.find("least squares, Eqs. (7)-(12)"), std::string::npos);
  EXPECT_NE(r.out.find("combinations the data does not determine"), std::string::npos);
  EXPECT_NE(r.out.find("Ixx1"), std::string::npos);
  // This plant's lengths are Table 2's: the fit explains the data to about a count, no warning
  // (the misfit side: tests/sysid_misfit_test.cpp), and the report says what was held.
  EXPECT_EQ(r.out.find("WARNING"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("held at Table 2: L1, R1, r1, r2\n"), std::string::npos) << r.out;
  auto p = model::load_params_yaml(f.path("fitted.yaml"));
  ASSERT_TRUE(p) << p.message();
  EXPECT_LT(rel(p->Ixx1, truth().Ixx1), 0.01);
  EXPECT_TRUE(fs::exists(f.path("report.json")));
  std::ifstream js(f.path("report.json"));
  const std::string json((std::istreambuf_iterator<char>(js)), {});
  EXPECT_NE(json.find("\"moved_percent\""), std::string::npos);
  EXPECT_NE(json.find("\"undetermined\""), std::string::npos);
  EXPECT_NE(json.find("\"model_fits\": true"), std::string::npos);
  EXPECT_NE(json.find("\"determined\": true"), std::string::npos);

  // Fig. 3's comparison on the held-out recording: the fit passes a bound Table 2 fails.
  auto v = run_command({RDIP_BIN, "validate", f.path("fitted.yaml"), sine, "--out-dir", f.path("val"), "--max-rms", "0.005"});
  EXPECT_EQ(v.exit_code, 0) << v.err << v.out;
  std::printf("%s", v.out.c_str());
  EXPECT_NE(v.out.find("open loop over the whole recording"), std::string::npos);
  EXPECT_TRUE(fs::exists(f.path("val/validate.csv")));
  EXPECT_TRUE(fs::exists(f.path("val/validate.json")));
  if (fs::exists("/usr/bin/gnuplot")) {
    EXPECT_TRUE(fs::exists(f.path("val/validate.png")));
  }
  {
    std::ofstream t2(f.path("table2.yaml"));
    t2 << model::to_yaml(measured(truth()));
  }
  auto bad = run_command({RDIP_BIN, "validate", f.path("table2.yaml"), sine, "--max-rms", "0.005"});
  EXPECT_EQ(bad.exit_code, 4) << bad.err << bad.out;
  const auto nan = run_command({RDIP_BIN, "validate", f.path("table2.yaml"), sine, "--max-rms", "nan"});
  EXPECT_EQ(nan.exit_code, 2);
  EXPECT_NE(nan.err.find("must be a finite number >= 0, got nan"), std::string::npos) << nan.err;
}

TEST(SysidIdentify, BadRecordingsGetClearErrorsAndNothingStoredIsLost) {
  Files f("bad");
  const auto good = recording(kSwing, 3);
  auto with = [&](const std::string& name, const std::function<void(sysid::Recording&)>& edit) {
    auto r = good;
    edit(r);
    return f.write(name, r);
  };
  // A params file already at --out must survive every failed run.
  const std::string out = f.path("params.yaml");
  { std::ofstream(out) << "M1: 0.2\n"; }
  auto expect_error = [&](const std::string& file, const std::string& message, int code = 2) {
    auto r = run_command({RDIP_BIN, "identify", file, "--out", out, "--no-fit"});
    EXPECT_EQ(r.exit_code, code) << file << ": " << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << r.err;
    std::ifstream in(out);
    EXPECT_EQ(std::string((std::istreambuf_iterator<char>(in)), {}), "M1: 0.2\n");
  };
  expect_error(with("gap.csv", [](auto& r) { r.samples.erase(r.samples.begin() + 3000, r.samples.begin() + 3050); }),
               "gap of 51 ms");
  expect_error(with("short.csv", [](auto& r) { r.samples.resize(1500); }), "too short");
  expect_error(with("saturated.csv",
                    [](auto& r) {
                      for (auto& s : r.samples) s.beta = std::min(s.beta, 0.05);
                    }),
               "beta is saturated");
  const auto nan = with("nan.csv", [](auto&) {});
  {
    std::ifstream in(nan);
    std::string text((std::istreambuf_iterator<char>(in)), {});
    const auto pos = text.find("\n", text.find("u_cmd,u,flags") + 500);
    text.replace(pos + 1, text.find(',', pos + 1) - pos - 1, "nan");
    std::ofstream(nan) << text;
  }
  expect_error(nan, "column 't' is nan");
  {
    std::ofstream(f.path("columns.csv")) << "t,theta,alpha\n0,0,0\n";
  }
  expect_error(f.path("columns.csv"), "wrong columns");
  expect_error(f.path("missing.csv"), "missing.csv");
  // A recording in which the arm never rests: no free swing to fit.
  expect_error(with("moving.csv", [](auto& r) {
    for (std::size_t k = 0; k < r.samples.size(); ++k) r.samples[k].theta = 1e-3 * k;
  }), "s of free swing (arm at rest", 3);
  // An output that is an input is refused before anything is written.
  const std::string kept = with("kept.csv", [](auto&) {});
  const std::string before = test::read_file(kept);
  auto r = run_command({RDIP_BIN, "identify", kept, "--out", kept, "--no-fit"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--out '" + kept + "' is the input '" + kept + "': give another --out"), std::string::npos) << r.err;
  r = run_command({RDIP_BIN, "identify", kept, "--out", out, "--report", kept, "--no-fit"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--report '" + kept + "' is the input"), std::string::npos) << r.err;
  EXPECT_EQ(test::read_file(kept), before);
  // The fit's options are refused with --no-fit, a NaN threshold always.
  expect_refused({RDIP_BIN, "identify", kept, "--out", out, "--no-fit", "--fix", "M1"},
                 "--fix takes effect only with the fit (drop --no-fit)");
  expect_refused({RDIP_BIN, "identify", kept, "--out", out, "--no-fit", "--strict"},
                 "--strict takes effect only with the fit (drop --no-fit)");
  expect_refused({RDIP_BIN, "identify", kept, "--out", out, "--length-bound", "0.2"},
                 "--length-bound takes effect only with --fit-lengths");
  expect_refused({RDIP_BIN, "identify", kept, "--out", out, "--threshold", "nan"},
                 "--threshold: must be a number > 0, got nan");
}

// A bad fit or filter option is refused as the command line is read (before any recording is
// read), naming the flag as typed and the value.
TEST(SysidIdentify, BadOptionValuesNameTheFlag) {
  const std::string dir = testing::TempDir();
  for (const auto& [flag, value] : std::vector<std::pair<std::string, std::string>>{
           {"--segment", "0.02"}, {"--segment", "nan"}, {"--max-iterations", "-1"}, {"--cutoff-hz", "-1"},
           {"--cutoff-hz", "inf"}, {"--length-bound", "1"}, {"--max-floor-ratio", "1"}}) {
    test::expect_refused_naming({RDIP_BIN, "identify", dir + "sysid_values_none.csv", "--out", dir + "sysid_values.yaml",
                                 flag, value},
                                flag, value);
    EXPECT_FALSE(fs::exists(dir + "sysid_values.yaml"));
  }
}

}  // namespace
}  // namespace rdip::test
