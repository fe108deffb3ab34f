// `rdip record` end to end (issue 6): the real virtual_rig and hardware_bridge over UDP and
// Cyclone DDS on loopback, the real rdip binary driving excitation programs through the bridge;
// the recordings read back with libs/sysid. Domains 80..83 and 87, UDP ports 6300..6331 (one pair per
// test, below every DDS port).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <regex>
#include <sstream>
#include <thread>

#include "model/params.h"
#include "rt_process.h"
#include "sysid/excitation.h"
#include "sysid/recording.h"
#include "test_util/refused.h"
#include "test_util/run_command.h"

namespace rdip::test {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

// A virtual rig and a bridge on `domain`, as real processes (stopped by the destructor).
class RigProcesses {
 public:
  RigProcesses(int domain, int port, const std::vector<std::string>& rig_args = {},
               const std::vector<std::string>& bridge_args = {})
      : domain_(std::to_string(domain)), prefix_("rec_test/" + domain_) {
    use_loopback_cyclone();
    const std::string key = make_link_key("rec_test_" + domain_);
    std::vector<std::string> rig{RDIP_VIRTUAL_RIG, "--port", std::to_string(port), "--domain", domain_,
                                 "--topic-prefix", prefix_, "--link-key", key};
    rig.insert(rig.end(), rig_args.begin(), rig_args.end());
    for (auto& a : secure_as("rig")) rig.push_back(a);
    rig_.emplace(rig);
    std::this_thread::sleep_for(50ms);
    // --link-timeout-ms: a loaded test machine may stall the rig for tens of ms.
    std::vector<std::string> bridge{RDIP_BRIDGE, "--rig-port", std::to_string(port), "--port",
                                    std::to_string(port + 1), "--domain", domain_, "--topic-prefix",
                                    prefix_, "--no-realtime", "--link-timeout-ms", "500", "--link-key", key};
    bridge.insert(bridge.end(), bridge_args.begin(), bridge_args.end());
    for (auto& a : secure_as("bridge")) bridge.push_back(a);
    bridge_.emplace(bridge);
  }
  ~RigProcesses() {
    if (bridge_) bridge_->stop();
    if (rig_) rig_->stop();
  }
  // The DDS arguments of an rdip record on this rig (as the recorder's identity). --wait 30: on a
  // loaded test machine the secured discovery may take longer than the default 5 s before the
  // first State, and before the bridge's lifecycle and Command readers match (ACTIVATE waits).
  std::vector<std::string> dds_args() const {
    std::vector<std::string> a{"--domain", domain_, "--topic-prefix", prefix_, "--wait", "30"};
    for (auto& s : secure_as("recorder")) a.push_back(s);
    return a;
  }
  // Stops the bridge; its exit JSON (loop statistics).
  std::string stop_bridge() {
    EXPECT_EQ(bridge_->stop(), 0) << bridge_->err();
    return bridge_->out();
  }

 private:
  std::string domain_, prefix_;
  std::optional<Process> rig_, bridge_;
};

// A path in the temporary directory, nothing there (rdip record refuses an existing --out).
std::string temp_file(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / name;
  fs::remove(p);
  return p.string();
}

// The numbers of rdip record's summary line.
struct Summary {
  long rows = -1, missed = -1, repeats = -1;
  double duration = -1;
};
Summary parse_summary(const std::string& out) {
  Summary s;
  std::smatch m;
  if (std::regex_search(out, m, std::regex(R"((\d+) rows, ([0-9.]+) s, (\d+) samples missed \(seq gaps\), (\d+) repeated)"))) {
    s.rows = std::stol(m[1]);
    s.duration = std::stod(m[2]);
    s.missed = std::stol(m[3]);
    s.repeats = std::stol(m[4]);
  }
  return s;
}

struct Range {
  double lo = 1e300, hi = -1e300;
  void add(double v) { lo = std::min(lo, v), hi = std::max(hi, v); }
  double span() const { return hi - lo; }
};

// What every excitation run must satisfy: a whole, usable recording of the program, the rig
// driven by it (u = the program's levels, applied one bridge cycle later), the arm back at rest.
void expect_recording_of(const std::string& path, const std::string& spec, const CommandResult& run,
                         double min_length = 2.0) {
  const auto e = sysid::parse_excitation(spec);
  ASSERT_TRUE(e) << e.message();
  auto rec = sysid::read_csv(path);
  ASSERT_TRUE(rec) << rec.message();
  EXPECT_EQ(rec->rig, "rig0");
  EXPECT_EQ(rec->excitation, sysid::to_string(*e));
  EXPECT_EQ(rec->note, "record_cli_test");
  // The bridge publishes every rig sample (also the older of two that reach one loop), so the
  // recording passes identification's checks as they are: no gap, nothing flagged.
  sysid::RecordingChecks checks;
  checks.min_duration = min_length;
  const auto problems = sysid::check_recording(*rec, checks);
  EXPECT_TRUE(problems.empty()) << join_problems(problems);

  const auto& s = rec->samples;
  ASSERT_GT(s.size(), 100u);
  const double length = s.back().t - s.front().t;
  const double program = sysid::excitation_duration(*e);
  // The program, plus the activation before it and the ramp to rest after it (< 0.5 s here).
  EXPECT_GE(length, program) << run.out;
  EXPECT_LE(length, program + 1.0) << run.out;
  // One row per rig sample, each on the rig's 1 ms clock, none missing.
  long skipped = 0;
  for (std::size_t i = 1; i < s.size(); ++i) {
    const double periods = (s[i].t - s[i - 1].t) / 1e-3;
    ASSERT_NEAR(periods, std::round(periods), 1e-3) << "t = " << s[i].t;
    skipped += std::lround(periods) - 1;
  }
  EXPECT_EQ(static_cast<long>(s.size()) + skipped, std::lround(length / 1e-3) + 1);
  // Every State accounted for: a row, a repeat of the previous rig sample, or lost (seq gap).
  const Summary sum = parse_summary(run.out);
  EXPECT_EQ(sum.rows, static_cast<long>(s.size())) << run.out;
  EXPECT_EQ(static_cast<long>(s.back().seq - s.front().seq), sum.rows - 1 + sum.repeats + sum.missed) << run.out;
  EXPECT_LE(sum.missed, 2) << run.out;  // DDS losses on loopback (best effort): essentially none
  EXPECT_LE(skipped, sum.missed) << run.out;  // a rig sample is missing only where DDS lost its State
  std::printf("%s: %zu rows for %.3f s: %ld rig samples not published by the bridge, %ld repeated States\n",
              path.c_str(), s.size(), length, skipped, sum.repeats);

  Range alpha, beta, dtheta;
  double u_cmd_max = 0, u_cmd_on = 0, u_on = 0;  // [s] of rig time with u_cmd, u nonzero
  long u_off_program = 0, u_follows = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    alpha.add(s[i].alpha);
    beta.add(s[i].beta);
    dtheta.add(s[i].dtheta);
    u_cmd_max = std::max(u_cmd_max, std::abs(s[i].u_cmd));
    if (i + 1 < s.size()) {
      u_cmd_on += s[i].u_cmd != 0 ? s[i + 1].t - s[i].t : 0.0;
      u_on += s[i].u != 0 ? s[i + 1].t - s[i].t : 0.0;
    }
    // The bridge applies the Command that answered one of the last few States (the previous one
    // unless the machine is loaded; a loop that published two rig samples adds one row). 20 rows
    // is 20 ms of rig time: a loaded machine delayed the recorder's answers past 4 rows in 4.7 %
    // of a sine's rows (the bridge's latency p99 5.5 ms, its longest 10 ms, in such runs).
    for (std::size_t back = 1; back <= 20 && back <= i; ++back)
      if (s[i].u == s[i - back].u_cmd) {
        ++u_follows;
        break;
      }
    // Free swing: 0 or +-amplitude, or the brake into a rest (ExcitationPlayer: -theta' / kBrakeTau
    // of the row's own State, when a loaded machine applied the doublet late and the arm still
    // moves as the rest begins; the file keeps theta' to 7 digits).
    const double brake = std::clamp(-s[i].dtheta / sysid::ExcitationPlayer::kBrakeTau, -e->amplitude, e->amplitude);
    if (e->kind == sysid::Excitation::Kind::kFreeSwing && s[i].u_cmd != 0 &&
        std::abs(std::abs(s[i].u_cmd) - e->amplitude) > 1e-9 && std::abs(s[i].u_cmd - brake) > 1e-5 * e->amplitude)
      ++u_off_program;
  }
  EXPECT_GT(alpha.span(), 0.05) << "the pendulum did not swing";
  EXPECT_NEAR(u_cmd_max, e->amplitude, 0.02 * e->amplitude);
  EXPECT_EQ(u_off_program, 0) << "free-swing commands are 0, +-amplitude or the brake into a rest";
  // The program's time on (free-swing: the doublets, 4 (k+1) T each; sine: its duration).
  double on = e->duration;
  if (e->kind == sysid::Excitation::Kind::kFreeSwing) {
    on = 0;
    for (int k = 0; k < e->repeats; ++k) on += 4 * (k + 1) * e->pulse;
  }
  EXPECT_NEAR(u_cmd_on, on, 0.02 * on + 0.005);
  EXPECT_NEAR(u_on, on, 0.02 * on + 0.02);  // + the bridge's ramp to rest after DEACTIVATE
  EXPECT_GT(static_cast<double>(u_follows), 0.97 * static_cast<double>(s.size())) << "u is not the commanded u";
  EXPECT_LT(std::max(-dtheta.lo, dtheta.hi), sysid::excitation_peak_speed(*e) * 1.2 + 0.5);
  EXPECT_GT(std::max(-dtheta.lo, dtheta.hi), sysid::excitation_peak_speed(*e) * 0.6);
  // The arm ends at rest with the motor off (the bridge INACTIVE after DEACTIVATE).
  EXPECT_LT(std::abs(s.back().dtheta), 0.1);
  EXPECT_EQ(s.back().flags & 1u, 0u) << "motor still enabled at the end";
  EXPECT_EQ(s.front().flags & 1u, 0u) << "the recording starts before ACTIVATE";
}

TEST(RecordCli, FreeSwingProgramIsRecordedWhole) {
  RigProcesses rig(80, 6300);
  const std::string out = temp_file("record_cli_free_swing.csv");
  const std::string spec = "free-swing amplitude=8 pulse=0.1 rest=1.5 repeats=2 lead=0.5";
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = run_command(cat({RDIP_BIN, "record", "--out", out, "--excite", spec, "--note", "record_cli_test"},
                                    rig.dds_args()));
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_LT(wall, 4.7 + 4.0) << r.out;
  expect_recording_of(out, spec, r);
  const std::string json = rig.stop_bridge();
  EXPECT_NE(json.find("\"speed_trips\": 0"), std::string::npos) << json;
  std::printf("%sbridge: %s", r.out.c_str(), json.c_str());
  fs::remove(out);
}

// The bridge's model-based rate estimates (--rate-estimator) on a free swing of the virtual rig
// (its arm behind a velocity loop, so the arm's acceleration is not exactly u): the recorded
// pendulum rates against the lag-free central difference of the recorded angles over +-5 ms,
// beside the plain 10-sample backward difference of the same angles (what `--rate-estimator
// difference` publishes). The observer and the compensated difference must cut the error by half at least.
TEST(RecordCli, TheBridgesModelBasedRatesLeadTheBackwardDifference) {
  for (const std::string estimator : {"observer", "compensated"}) {
    RigProcesses rig(87, 6320, {}, {"--rate-estimator", estimator});
    const std::string out = temp_file("record_cli_rates.csv");
    const std::string spec = "free-swing amplitude=30 pulse=0.15 rest=1.5 repeats=1 lead=0.5";
    const auto r = run_command(cat({RDIP_BIN, "record", "--out", out, "--excite", spec, "--note", "rates"},
                                      rig.dds_args()));
    ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
    auto rec = sysid::read_csv(out);
    ASSERT_TRUE(rec) << rec.message();
    const auto& s = rec->samples;
    double se_published = 0, se_difference = 0, peak = 0;
    int n = 0;
    for (std::size_t k = 10; k + 5 < s.size(); ++k) {
      // Only where the 15 samples around k are contiguous on the rig's 1 ms clock.
      if (std::abs(s[k + 5].t - s[k - 10].t - 0.015) > 1e-4) continue;
      for (auto angle : {&sysid::Sample::alpha, &sysid::Sample::beta}) {
        const double rate = angle == &sysid::Sample::alpha ? s[k].dalpha : s[k].dbeta;
        const double central = (s[k + 5].*angle - s[k - 5].*angle) / (s[k + 5].t - s[k - 5].t);
        const double backward = (s[k].*angle - s[k - 10].*angle) / (s[k].t - s[k - 10].t);
        se_published += (rate - central) * (rate - central);
        se_difference += (backward - central) * (backward - central);
        peak = std::max(peak, std::abs(central));
        ++n;
      }
    }
    ASSERT_GT(n, 2000) << estimator;
    EXPECT_GT(peak, 5.0) << estimator << ": the program did not swing the pendulums";
    const double published = std::sqrt(se_published / n), difference = std::sqrt(se_difference / n);
    EXPECT_LT(published, 0.5 * difference) << estimator;
    std::printf("%s: RMS against the central difference %.4f rad/s, the backward difference %.4f (peak %.1f)\n",
                estimator.c_str(), published, difference, peak);
    fs::remove(out);
  }
}

// The sine of Fig. 3 (short), with a second recorder listening alongside: without --excite it
// records the same rig for a fixed time, its u_cmd the Commands of the first.
TEST(RecordCli, SineProgramAndAPassiveRecorderAlongside) {
  RigProcesses rig(81, 6310);
  const std::string out = temp_file("record_cli_sine.csv"), observed = temp_file("record_cli_observer.csv");
  const std::string spec = "sine duration=1 rest=0.5 lead=0.3";
  Process observer(cat({RDIP_BIN, "record", "--out", observed, "--duration", "1.2", "--note", "observer"},
                          rig.dds_args()));
  const auto r = run_command(cat({RDIP_BIN, "record", "--out", out, "--excite", spec, "--note", "record_cli_test"},
                                    rig.dds_args()));
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  expect_recording_of(out, spec, r, 1.5);  // the program is 1.8 s, shorter than identification needs

  ASSERT_EQ(observer.wait(5.0), 0) << observer.err();
  const auto obs = sysid::read_csv(observed);
  ASSERT_TRUE(obs) << obs.message();
  EXPECT_EQ(obs->excitation, "none");
  ASSERT_FALSE(obs->samples.empty());
  EXPECT_LT(obs->samples.back().t, 1.2);
  EXPECT_GT(obs->samples.back().t, 1.19);
  EXPECT_GE(obs->samples.size(), 600u) << observer.out();
  const bool saw_commands = std::any_of(obs->samples.begin(), obs->samples.end(), [](const auto& s) { return s.u_cmd != 0; });
  EXPECT_TRUE(saw_commands) << "the passive recorder did not see the excitation's Commands";

  // SIGTERM stops a recording early and still writes the file (over the last one: --force).
  Process stopped(cat({RDIP_BIN, "record", "--out", observed, "--duration", "60", "--force"}, rig.dds_args()));
  std::this_thread::sleep_for(1000ms);
  EXPECT_EQ(stopped.stop(), 0) << stopped.err();
  EXPECT_NE(stopped.out().find("stopped early"), std::string::npos) << stopped.out();
  const auto part = sysid::read_csv(observed);
  ASSERT_TRUE(part) << part.message();
  EXPECT_GT(part->samples.size(), 100u);
  EXPECT_LT(part->samples.back().t, 5.0);
  fs::remove(out);
  fs::remove(observed);
}

// The whole path of issue 6 with the real processes: a free-swing recording through the bridge
// of a rig whose pendulums are 15 % off Table 2, then rdip identify on the file.
TEST(RecordCli, RecordingThroughTheBridgeIdentifiesTheRig) {
  const double ixx1 = 1.0415e-3 * 1.15, ixx2 = 8.8210e-4 * 0.85;
  RigProcesses rig(83, 6330, {"--set", "Ixx1=" + std::to_string(ixx1), "--set", "Ixx2=" + std::to_string(ixx2),
                              "--count-noise", "0.5"});
  const std::string out = temp_file("record_cli_identify.csv"), params = temp_file("record_cli_identify.yaml");
  const auto r = run_command(cat({RDIP_BIN, "record", "--out", out, "--excite",
                                     "free-swing amplitude=8 pulse=0.1 rest=3 repeats=2 lead=0.5", "--note", "identify"},
                                    rig.dds_args()));
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  const auto id = run_command({RDIP_BIN, "identify", out, "--out", params, "--max-iterations", "30"});
  ASSERT_EQ(id.exit_code, 0) << id.out << id.err;
  std::printf("%s", id.out.c_str());
  std::smatch m;
  ASSERT_TRUE(std::regex_search(id.out, m, std::regex(R"(Ixx1 ([0-9.e-]+) kg m\^2)"))) << id.out;
  EXPECT_NEAR(std::stod(m[1]), ixx1, 0.03 * ixx1) << "least squares";
  auto fitted = model::load_params_yaml(params);
  ASSERT_TRUE(fitted) << fitted.message();
  EXPECT_NEAR(fitted->Ixx1, ixx1, 0.02 * ixx1);
  EXPECT_NEAR(fitted->Ixx2, ixx2, 0.02 * ixx2);
  fs::remove(out);
  fs::remove(params);
}

TEST(RecordCli, BadInputAndFailedRunsKeepExistingFiles) {
  use_loopback_cyclone();
  const std::string out = temp_file("record_cli_bad.csv");
  const std::vector<std::string> base{RDIP_BIN, "record", "--out", out, "--domain", "82", "--topic-prefix", "rec_test/82"};
  const std::vector<std::pair<std::vector<std::string>, std::string>> refused = {
      // A bad spec is refused by name, before any DDS.
      {cat(base, {"--excite", "wobble amplitude=3"}), "unknown kind 'wobble'"},
      {cat(base, {"--excite", "free-swing amplitude=lots"}), "amplitude='lots'"},
      {cat(base, {"--excite", "sine frequency=0"}), "frequency must be in"},
      // Too fast for the bridge: 50 rad/s^2 for 3 x 0.2 s is 30 rad/s.
      {cat(base, {"--excite", "free-swing amplitude=50 pulse=0.2 repeats=3"}), "above --max-arm-speed 20"},
      {cat(base, {"--excite", "free-swing", "--max-arm-speed", "30"}), "--max-arm-speed must be"},
      // The length: from the program with --excite, from --duration without.
      {base, "--duration"},
      {cat(base, {"--excite", "sine", "--duration", "3"}), "--duration"},
      {{RDIP_BIN, "record", "--duration", "1"}, "--out"},
      {cat(base, {"--duration", "1", "--max-arm-speed", "5"}), "--max-arm-speed takes effect only with --excite"},
  };
  for (const auto& [argv, says] : refused) expect_refused(argv, says);

  // An output that cannot be written: status 1, before waiting for any bridge.
  auto r = run_command({RDIP_BIN, "record", "--out", "/nonexistent_dir/r.csv", "--duration", "1", "--domain", "82"});
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.err.find("/nonexistent_dir/r.csv"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("No such file or directory"), std::string::npos) << r.err;

  // No bridge: status 3 after --wait, and an existing file at --out is left as it was.
  { std::ofstream(out) << "precious\n"; }
  // An existing recording is not written over without --force (bad input, before any DDS).
  expect_refused(cat(base, {"--excite", "sine", "--wait", "1"}),
                 "exists (a recording cannot be made again): give another, or --force");
  const auto t0 = std::chrono::steady_clock::now();
  r = run_command(cat(base, {"--excite", "sine", "--wait", "1", "--force"}));
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_NE(r.err.find("no State from the bridge on domain 82 topic rec_test/82/state"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("within 1 s"), std::string::npos) << r.err;
  EXPECT_LT(wall, 3.0);
  std::stringstream kept;
  kept << std::ifstream(out).rdbuf();
  EXPECT_EQ(kept.str(), "precious\n");
  for (const auto& f : fs::directory_iterator(fs::temp_directory_path()))
    EXPECT_EQ(f.path().filename().string().rfind("record_cli_bad.csv.tmp", 0), std::string::npos) << f.path();
  fs::remove(out);
}

}  // namespace
}  // namespace rdip::test
