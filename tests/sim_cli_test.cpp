// `rdip sim` end to end: the real binary, its exit statuses, its one-line errors and its CSV,
// checked against model::simulate called in-process.
#include <gtest/gtest.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "model/params.h"
#include "model/simulate.h"
#include "test_util/run_command.h"

namespace rdip {
namespace {

namespace fs = std::filesystem;
using test::CommandResult;
using test::read_file;
using test::run_command;
using test::split_lines;

constexpr const char* kHeader = "t,theta,alpha,beta,dtheta,dalpha,dbeta,u";

CommandResult sim(const std::vector<std::string>& args) {
  std::vector<std::string> argv{RDIP_BIN, "sim"};
  argv.insert(argv.end(), args.begin(), args.end());
  return run_command(argv);
}

// A path unique to the running test (parameterised names carry a '/'), so tests never share files.
std::string temp_path(const std::string& leaf) {
  const auto* info = testing::UnitTest::GetInstance()->current_test_info();
  std::string name = std::string("sim_cli_") + info->test_suite_name() + "_" + info->name();
  std::replace(name.begin(), name.end(), '/', '_');
  return testing::TempDir() + name + "_" + leaf;
}

// A fresh, empty directory for the running test.
fs::path temp_dir() {
  const fs::path dir = temp_path("dir");
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string write_file(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

std::vector<std::string> dir_entries(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// The rows of `rdip sim` output, each t, the six states and u, parsed exactly.
std::vector<std::vector<double>> parse_rows(const std::string& csv) {
  const std::vector<std::string> lines = split_lines(csv);
  EXPECT_FALSE(lines.empty());
  if (lines.empty()) return {};
  EXPECT_EQ(lines[0], kHeader);
  std::vector<std::vector<double>> rows;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    std::vector<double> row;
    const char* p = lines[i].data();
    const char* end = p + lines[i].size();
    while (p < end) {
      double v;
      const auto r = std::from_chars(p, end, v);
      EXPECT_EQ(r.ec, std::errc()) << "line " << i + 1 << ": " << lines[i];
      if (r.ec != std::errc()) return rows;
      row.push_back(v);
      p = r.ptr < end && *r.ptr == ',' ? r.ptr + 1 : r.ptr;
    }
    EXPECT_EQ(row.size(), 8u) << "line " << i + 1 << ": " << lines[i];
    rows.push_back(row);
  }
  return rows;
}

std::string exact(double v) {
  char buf[32];
  return std::string(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
}

std::vector<double> as_row(const model::Sample& s) {
  return {s.t, s.x.theta, s.x.alpha, s.x.beta, s.x.dtheta, s.x.dalpha, s.x.dbeta, s.u};
}

std::vector<std::vector<double>> in_process(const model::Params& p, const model::State& x0,
                                            const model::InputSignal& input,
                                            const model::SimOptions& o) {
  auto samples = model::simulate(model::coefficients(p), x0, input, o);
  EXPECT_TRUE(samples.ok()) << samples.message();
  std::vector<std::vector<double>> rows;
  if (samples.ok())
    for (const auto& s : *samples) rows.push_back(as_row(s));
  return rows;
}

double max_state_difference(const std::vector<std::vector<double>>& a,
                            const std::vector<std::vector<double>>& b) {
  EXPECT_EQ(a.size(), b.size());
  double d = 0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i)
    for (std::size_t j = 1; j <= 6; ++j) d = std::max(d, std::abs(a[i][j] - b[i][j]));
  return d;
}

// The contract for every error: the status, nothing on stdout, one line on stderr.
void expect_error(const CommandResult& r, int exit_code, const std::string& who,
                  const std::string& phrase) {
  EXPECT_EQ(r.exit_code, exit_code) << r.err;
  EXPECT_EQ(r.out, "");
  ASSERT_FALSE(r.err.empty());
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_EQ(r.err.back(), '\n');
  EXPECT_EQ(r.err.rfind(who + ": ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find(phrase), std::string::npos) << "wanted '" << phrase << "' in: " << r.err;
}

const model::State kX0{0.1, -3.0, 0.2, 0.5, -1.0, 2.0};
const std::vector<std::string> kX0Arg{"--x0", "0.1,-3,0.2,0.5,-1,2"};

std::vector<std::string> with_x0(std::vector<std::string> args) {
  args.insert(args.begin(), kX0Arg.begin(), kX0Arg.end());
  return args;
}

TEST(RdipCli, HelpListsSubcommandsAndExitsZero) {
  const CommandResult top = run_command({RDIP_BIN, "--help"});
  EXPECT_EQ(top.exit_code, 0);
  EXPECT_NE(top.out.find("sim"), std::string::npos) << top.out;
  const CommandResult sub = sim({"--help"});
  EXPECT_EQ(sub.exit_code, 0);
  EXPECT_NE(sub.out.find("--x0"), std::string::npos) << sub.out;
  EXPECT_EQ(sub.err, "");
}

TEST(RdipCli, VersionIsTheProjectVersion) {
  const CommandResult r = run_command({RDIP_BIN, "--version"});
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.out, std::string("rdip ") + RDIP_VERSION + "\n");
}

// Every service answers --version with its name and the project's version (core/command_line.h).
TEST(RdipCli, EveryServiceHasTheProjectVersion) {
  std::stringstream list(RDIP_SERVICES);
  int services = 0;
  for (std::string bin; std::getline(list, bin, ','); ++services) {
    const CommandResult r = run_command({bin, "--version"});
    const std::string name = std::filesystem::path(bin).filename().string();
    EXPECT_EQ(r.exit_code, 0) << name << ": " << r.err;
    EXPECT_EQ(r.out, name + " " + RDIP_VERSION + "\n");
    EXPECT_EQ(r.err, "") << name;
  }
  EXPECT_EQ(services, 7);
}

TEST(RdipCli, MissingOrUnknownSubcommandIsBadInput) {
  expect_error(run_command({RDIP_BIN}), 2, "rdip", "give a subcommand");
  expect_error(run_command({RDIP_BIN, "simulate"}), 2, "rdip", "simulate");
}

TEST(SimCli, HeaderIsExact) {
  const CommandResult r = sim({"--duration", "0.01", "--u", "0"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(split_lines(r.out).at(0), kHeader);
  EXPECT_EQ(r.err, "");
}

TEST(SimCli, ConstantInputMatchesInProcessSimulateExactly) {
  const CommandResult r = sim(with_x0({"--u", "3.5", "--duration", "0.5", "--sample", "0.05"}));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  model::SimOptions o;
  o.duration = 0.5;
  o.sample = 0.05;
  // Exact equality: the CSV's numbers must read back as the very doubles simulate() computed.
  EXPECT_EQ(parse_rows(r.out), in_process({}, kX0, {{0.0, 3.5}}, o));
}

TEST(SimCli, RowsRunFromZeroToTheDurationInclusive) {
  const CommandResult r = sim({"--u", "1", "--duration", "0.3", "--sample", "0.02"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rows = parse_rows(r.out);
  ASSERT_EQ(rows.size(), 16u);
  EXPECT_EQ(rows.front()[0], 0.0);
  EXPECT_NEAR(rows.back()[0], 0.3, 1e-12);
}

TEST(SimCli, DefaultX0IsTheUprightEquilibrium) {
  const CommandResult r = sim({"--u", "0", "--duration", "0.1"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const auto& row : parse_rows(r.out))
    for (std::size_t j = 1; j < 8; ++j) EXPECT_EQ(row[j], 0.0);
}

TEST(SimCli, InputCsvColumnsInEitherOrderGiveTheSameRun) {
  const std::string a = write_file(temp_path("a.csv"), "t_start,u\n0,2\n0.1,-3\n");
  const std::string b = write_file(temp_path("b.csv"), "u,t\n2,0\n-3,0.1\n");
  const CommandResult ra = sim(with_x0({"--input", a, "--duration", "0.3"}));
  const CommandResult rb = sim(with_x0({"--input", b, "--duration", "0.3"}));
  ASSERT_EQ(ra.exit_code, 0) << ra.err;
  ASSERT_EQ(rb.exit_code, 0) << rb.err;
  EXPECT_EQ(ra.out, rb.out);
  model::SimOptions o;
  o.duration = 0.3;
  EXPECT_EQ(parse_rows(ra.out), in_process({}, kX0, {{0.0, 2.0}, {0.1, -3.0}}, o));
}

// Each u holds from its own time (inclusive) to the next one's.
TEST(SimCli, UColumnIsTheInputHeldAtEachRow) {
  const std::string in = write_file(temp_path("in.csv"), "t,u\n0,1\n0.05,-2\n0.12,4\n");
  const CommandResult r = sim({"--input", in, "--duration", "0.2", "--sample", "0.01"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rows = parse_rows(r.out);
  ASSERT_EQ(rows.size(), 21u);
  for (std::size_t i = 0; i < rows.size(); ++i)
    EXPECT_EQ(rows[i][7], i < 5 ? 1.0 : i < 12 ? -2.0 : 4.0) << "t = " << rows[i][0];
}

TEST(SimCli, CvodeRunsAndStaysCloseToRk4) {
  const std::vector<std::string> args{"--x0", "0,-3,0.1,0,0,0", "--u", "2", "--duration", "1"};
  std::vector<std::string> cvode_args = args;
  cvode_args.insert(cvode_args.end(), {"--integrator", "cvode"});
  const CommandResult rk4 = sim(args), cvode = sim(cvode_args);
  ASSERT_EQ(rk4.exit_code, 0) << rk4.err;
  ASSERT_EQ(cvode.exit_code, 0) << cvode.err;
  const double d = max_state_difference(parse_rows(rk4.out), parse_rows(cvode.out));
  EXPECT_LT(d, 1e-6);
  EXPECT_GT(d, 0.0);  // really two integrators
}

TEST(SimCli, CvodeToleranceOptionsAreUsed) {
  const std::vector<std::string> args{"--x0", "0,-3,0.1,0,0,0", "--u", "2", "--duration", "1",
                                      "--integrator", "cvode"};
  std::vector<std::string> loose = args;
  loose.insert(loose.end(), {"--rtol", "1e-4", "--atol", "1e-6"});
  const CommandResult tight = sim(args), coarse = sim(loose);
  ASSERT_EQ(tight.exit_code, 0) << tight.err;
  ASSERT_EQ(coarse.exit_code, 0) << coarse.err;
  EXPECT_GT(max_state_difference(parse_rows(tight.out), parse_rows(coarse.out)), 1e-9);
}

// The reference says how far it can be trusted (issue 26): on a chaotic run (arm spinning at
// 3 rad/s, undamped, near EP3) its own error beside RK4's divergence, one line on stderr.
TEST(SimCli, CvodeEstimatesItsOwnErrorAndSaysWhetherItJudgesRk4) {
  const std::vector<std::string> args{"--x0", "0,-0.4,0.1,3,2,2", "--u", "0", "--duration", "2", "--set", "c1=0",
                                      "--set", "c2=0", "--integrator", "cvode"};
  const CommandResult r = sim(args);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("the reference's own error"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("it judges RK4"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  std::vector<std::string> loose = args;
  loose.insert(loose.end(), {"--rtol", "1e-10", "--atol", "1e-12", "--max-order", "12"});
  const CommandResult l = sim(loose);
  ASSERT_EQ(l.exit_code, 0) << l.err;
  EXPECT_NE(l.err.find("NOT accurate enough to judge RK4"), std::string::npos) << l.err;
  EXPECT_NE(parse_rows(l.out), parse_rows(r.out));  // --max-order and the tolerances were used
  std::vector<std::string> quiet = args;
  quiet.push_back("--no-error-estimate");
  const CommandResult q = sim(quiet);
  ASSERT_EQ(q.exit_code, 0) << q.err;
  EXPECT_EQ(q.err, "");
  EXPECT_EQ(q.out, r.out);
}

TEST(SimCli, SetOverridesAParameter) {
  const std::vector<std::string> args = with_x0({"--u", "0", "--duration", "1", "--sample", "0.5"});
  std::vector<std::string> undamped = args;
  undamped.insert(undamped.end(), {"--set", "c1=0", "--set", "c2=0"});
  const CommandResult def = sim(args), set = sim(undamped);
  ASSERT_EQ(def.exit_code, 0) << def.err;
  ASSERT_EQ(set.exit_code, 0) << set.err;
  EXPECT_NE(def.out, set.out);
  model::Params p;
  p.c1 = p.c2 = 0;
  model::SimOptions o;
  o.sample = 0.5;
  EXPECT_EQ(parse_rows(set.out), in_process(p, kX0, {{0.0, 0.0}}, o));
}

TEST(SimCli, ParamsFileIsAppliedAndSetComesAfterIt) {
  const std::string yaml = write_file(temp_path("p.yaml"), "c1: 0\nc2: 0\n");
  const std::vector<std::string> args = with_x0({"--u", "0", "--duration", "1", "--sample", "0.5"});
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = args;
    a.insert(a.end(), extra.begin(), extra.end());
    const CommandResult r = sim(a);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return r.out;
  };
  const std::string from_file = with({"--params", yaml});
  EXPECT_EQ(from_file, with({"--set", "c1=0", "--set", "c2=0"}));
  const model::Params table2;
  EXPECT_EQ(with({"--params", yaml, "--set", "c1=" + exact(table2.c1), "--set",
                  "c2=" + exact(table2.c2)}),
            with({}));
}

TEST(SimCli, OutWritesTheFileAndNothingElse) {
  const fs::path dir = temp_dir();
  const std::vector<std::string> args{"--u", "1", "--duration", "0.1"};
  std::vector<std::string> to_file = args;
  to_file.insert(to_file.end(), {"--out", (dir / "run.csv").string()});
  const CommandResult r = sim(to_file);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(read_file(dir / "run.csv"), sim(args).out);
  EXPECT_EQ(dir_entries(dir), std::vector<std::string>{"run.csv"});  // no temporary left
}

TEST(SimCli, FailedRunLeavesAnExistingOutFileUntouched) {
  const fs::path dir = temp_dir();
  const std::string out = write_file((dir / "good.csv").string(), "a good earlier result\n");
  expect_error(sim({"--u", "1", "--duration", "0.1", "--dt", "0", "--out", out}), 2, "rdip sim",
               "--dt: must be a number > 0, got 0");
  expect_error(sim({"--u", "1", "--duration", "0.1", "--out", out, "--bogus"}), 2, "rdip sim",
               "--bogus");
  EXPECT_EQ(read_file(out), "a good earlier result\n");
  EXPECT_EQ(dir_entries(dir), std::vector<std::string>{"good.csv"});
}

TEST(SimCli, OutThatIsTheInputIsRefused) {
  const fs::path dir = temp_dir();
  const std::string in = write_file((dir / "u.csv").string(), "t,u\n0,1\n0.1,1\n");
  expect_error(sim({"--input", in, "--duration", "0.1", "--out", in}), 2, "rdip sim",
               "--out '" + in + "' is the input '" + in + "': give another --out");
  EXPECT_EQ(read_file(in), "t,u\n0,1\n0.1,1\n");
}

TEST(SimCli, UnwritableOutExitsOne) {
  const std::string out = (temp_dir() / "no_such_dir" / "run.csv").string();
  expect_error(sim({"--u", "1", "--duration", "0.1", "--out", out}), 1, "rdip sim",
               "cannot write '" + out + "'");
}

// A huge input drives the rates to infinity within the first sample period.
TEST(SimCli, BlowUpWritesTheRowsUpToItAndExitsThree) {
  const CommandResult r = sim({"--u", "1e300", "--duration", "1"});
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(r.err, "rdip sim: state became non-finite by t=0.01 s\n");
  const auto rows = parse_rows(r.out);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_TRUE(std::isfinite(rows[0][2]));
  EXPECT_FALSE(std::isfinite(rows[1][2]));
}

// Bad input of every kind: exit status 2 and one line on stderr that names the problem.
struct BadInput {
  const char* name;
  std::vector<std::string> args;
  const char* phrase;
  const char* csv = nullptr;   // when set, written to a file passed as --input
  const char* yaml = nullptr;  // when set, written to a file passed as --params
};

const BadInput kBadInputs[] = {
    {"unknown_option", {"--u", "0", "--duration", "1", "--bogus"}, "not expected: --bogus"},
    {"malformed_number", {"--u", "0", "--duration", "1x"}, "--duration: must be a number > 0, got 1x"},
    {"missing_duration", {"--u", "0"}, "--duration is required"},
    {"x0_count", {"--u", "0", "--duration", "1", "--x0", "0,0,0"}, "6 comma-separated numbers"},
    {"x0_malformed", {"--u", "0", "--duration", "1", "--x0", "0,0,0,0,0,y"}, "'y' is not a number"},
    {"x0_nan", {"--u", "0", "--duration", "1", "--x0", "0,nan,0,0,0,0"}, "must be finite"},
    {"no_input", {"--duration", "1"}, "give --u VALUE or --input FILE.csv"},
    {"u_and_input", {"--duration", "1", "--u", "0", "--input", "x.csv"}, "--u excludes --input"},
    {"u_nan", {"--duration", "1", "--u", "nan"}, "--u: must be a finite number, got nan"},
    {"missing_input_file", {"--duration", "1", "--input", "/nonexistent/in.csv"},
     "cannot read input file '/nonexistent/in.csv'"},
    {"csv_empty", {"--duration", "1"}, "empty file", ""},
    {"csv_no_rows", {"--duration", "1"}, "no data rows", "t,u\n"},
    {"csv_missing_u", {"--duration", "1"}, "missing column 'u'", "t\n0\n"},
    {"csv_missing_time", {"--duration", "1"}, "missing time column", "u\n0\n"},
    {"csv_unknown_column", {"--duration", "1"}, "unknown column 'volts'", "t,u,volts\n0,1,2\n"},
    {"csv_non_numeric", {"--duration", "1"}, ":3: u 'fast' is not a number",
     "t,u\n0,1\n0.1,fast\n"},
    {"csv_nan", {"--duration", "1"}, ":2: u must be finite", "t,u\n0,nan\n"},
    {"csv_decreasing", {"--duration", "1"}, ":4: times must increase", "t,u\n0,1\n0.2,1\n0.1,1\n"},
    {"csv_off_grid", {"--duration", "1"}, ":3: time 0.0105 s is not a multiple of dt",
     "t,u\n0,1\n0.0105,1\n"},
    {"csv_off_coarser_grid", {"--duration", "1", "--dt", "0.01"}, "not a multiple of dt (0.01 s)",
     "t,u\n0,1\n0.005,1\n"},
    {"csv_late_start", {"--duration", "1"}, ":2: the first time must be 0", "t,u\n0.1,1\n"},
    {"missing_params_file", {"--u", "0", "--duration", "1", "--params", "/nonexistent/p.yaml"},
     "cannot read parameter file '/nonexistent/p.yaml'"},
    {"params_unknown_key", {"--u", "0", "--duration", "1"}, "unknown parameter 'mass'", nullptr,
     "mass: 1\n"},
    {"params_invalid", {"--u", "0", "--duration", "1"}, "M1 must be > 0", nullptr, "M1: -1\n"},
    {"set_unknown", {"--u", "0", "--duration", "1", "--set", "mass=1"}, "unknown parameter 'mass'"},
    {"set_malformed", {"--u", "0", "--duration", "1", "--set", "c1"}, "expects NAME=VALUE"},
    {"set_non_numeric", {"--u", "0", "--duration", "1", "--set", "c1=x"}, "must be a number"},
    {"set_invalid", {"--u", "0", "--duration", "1", "--set", "c1=-1"},
     "invalid parameters: c1 must be >= 0"},
    {"duration_zero", {"--u", "0", "--duration", "0"}, "--duration: must be a number > 0, got 0"},
    {"duration_negative", {"--u", "0", "--duration", "-1"}, "--duration: must be a number > 0, got -1"},
    {"duration_inf", {"--u", "0", "--duration", "inf"}, "--duration: must be a number > 0, got inf"},
    {"duration_off_grid", {"--u", "0", "--duration", "1.0005"},
     "--duration (1.0005 s) must be a multiple of --dt (0.001 s)"},
    // Sizes are bounded before anything is allocated (1e12 s once aborted with std::bad_alloc).
    {"duration_too_many_rows", {"--u", "0", "--duration", "1e12"},
     "--duration (1e+12 s) over --sample (0.01 s) is more than 10000000 rows"},
    {"duration_too_many_steps", {"--u", "0", "--duration", "2e7", "--sample", "1e4"},
     "--duration (20000000 s) over --dt (0.001 s) is more than 1e+10 steps"},
    {"dt_zero", {"--u", "0", "--duration", "1", "--dt", "0"}, "--dt: must be a number > 0, got 0"},
    {"dt_negative", {"--u", "0", "--duration", "1", "--dt", "-0.001"}, "--dt: must be a number > 0, got -0.001"},
    {"dt_nan", {"--u", "0", "--duration", "1", "--dt", "nan"}, "--dt: must be a number > 0, got nan"},
    {"sample_zero", {"--u", "0", "--duration", "1", "--sample", "0"}, "--sample: must be a number > 0, got 0"},
    {"sample_inf", {"--u", "0", "--duration", "1", "--sample", "inf"}, "--sample: must be a number > 0, got inf"},
    {"duration_off_sample_grid", {"--u", "0", "--duration", "0.25", "--sample", "0.1"},
     "--duration (0.25 s) must be a multiple of --sample (0.1 s)"},
    {"sample_off_grid", {"--u", "0", "--duration", "1", "--sample", "0.0015"},
     "--sample (0.0015 s) must be a multiple of --dt (0.001 s)"},
    {"unknown_integrator", {"--u", "0", "--duration", "1", "--integrator", "euler"},
     "euler not in {rk4,cvode}"},
    {"tolerance_without_cvode", {"--u", "0", "--duration", "1", "--rtol", "1e-6"},
     "apply to --integrator cvode only"},
    {"cvode_tolerance_zero",
     {"--u", "0", "--duration", "1", "--integrator", "cvode", "--atol", "0"},
     "--atol: must be a number > 0, got 0"},
    {"max_order_without_cvode", {"--u", "0", "--duration", "1", "--max-order", "5"},
     "apply to --integrator cvode only"},
    {"estimate_without_cvode", {"--u", "0", "--duration", "1", "--no-error-estimate"},
     "--no-error-estimate applies to --integrator cvode only"},
    {"cvode_max_order_out_of_range",
     {"--u", "0", "--duration", "1", "--integrator", "cvode", "--max-order", "13"},
     "--max-order: must be in [1, 12], got 13"},
    {"cvode_rtol_nan", {"--u", "0", "--duration", "1", "--integrator", "cvode", "--rtol", "nan"},
     "--rtol: must be a number > 0, got nan"},
};

void PrintTo(const BadInput& c, std::ostream* os) { *os << c.name; }  // names, not bytes, in logs

class SimCliBadInput : public testing::TestWithParam<BadInput> {};

TEST_P(SimCliBadInput, ExitsTwoWithOneLineNamingTheProblem) {
  const BadInput& c = GetParam();
  std::vector<std::string> args = c.args;
  if (c.csv) args.insert(args.end(), {"--input", write_file(temp_path("in.csv"), c.csv)});
  if (c.yaml) args.insert(args.end(), {"--params", write_file(temp_path("p.yaml"), c.yaml)});
  expect_error(sim(args), 2, "rdip sim", c.phrase);
}

INSTANTIATE_TEST_SUITE_P(AllKinds, SimCliBadInput, testing::ValuesIn(kBadInputs),
                         [](const testing::TestParamInfo<BadInput>& info) {
                           return std::string(info.param.name);
                         });

}  // namespace
}  // namespace rdip
