#include "sim_command.h"

#include <CLI/CLI.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cli/cli.h"
#include "core/format.h"
#include "input_csv.h"
#include "model/cvode_check.h"
#include "model/params.h"
#include "model/simulate.h"
#include "cli/output_file.h"

namespace rdip::cli {

namespace {

constexpr const char* kWho = "rdip sim";

// The command line as given. prepare() checks all of it and turns it into a SimRun.
struct SimArgs {
  std::string x0 = "0,0,0,0,0,0";
  double u = 0;
  std::string input_path;
  double duration = 0;
  double dt = model::SimOptions{}.dt;
  double sample = model::SimOptions{}.sample;
  std::string integrator = "rk4";
  double rtol = model::CvodeOptions{}.rtol;
  double atol = model::CvodeOptions{}.atol;
  int max_order = model::CvodeOptions{}.max_order;
  bool no_estimate = false;
  std::string params_path;
  std::vector<std::string> sets;
  std::string out_path;
  // Whether these options were given at all, which their values cannot tell.
  bool u_given = false, input_given = false, tolerances_given = false, estimate_given = false;
};

struct SimRun {
  model::Coefficients h;
  model::State x0;
  model::InputSignal input;
  model::SimOptions options;
};

Result<model::State> parse_x0(const std::string& text) {
  std::vector<double> v;
  for (std::size_t start = 0;;) {
    const std::size_t comma = text.find(',', start);
    const std::string cell = text.substr(start, comma - start);
    const std::optional<double> x = parse_number(cell);
    if (!x) return Error{"--x0: '" + cell + "' is not a number"};
    if (!std::isfinite(*x)) return Error{"--x0: values must be finite, got '" + cell + "'"};
    v.push_back(*x);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (v.size() != 6)
    return Error{"--x0 expects 6 comma-separated numbers theta,alpha,beta,dtheta,dalpha,dbeta, "
                 "got " + std::to_string(v.size())};
  return model::State{v[0], v[1], v[2], v[3], v[4], v[5]};
}

Result<model::Params> load_params(const SimArgs& args) {
  auto p = model::params_from_options(args.params_path, args.sets);
  if (!p) return p;
  if (auto problems = model::validate(*p); !problems.empty())
    return Error{"invalid parameters: " + model::join_problems(problems)};
  return p;
}

Result<SimRun> prepare(const SimArgs& args) {
  SimRun run;
  model::SimOptions& o = run.options;
  o.integrator = args.integrator == "cvode" ? model::Integrator::kCvode : model::Integrator::kRk4;
  o.dt = args.dt;
  o.sample = args.sample;
  o.duration = args.duration;
  o.cvode.rtol = args.rtol;
  o.cvode.atol = args.atol;
  o.cvode.max_order = args.max_order;
  if (args.tolerances_given && o.integrator != model::Integrator::kCvode)
    return Error{"--rtol, --atol and --max-order apply to --integrator cvode only"};
  if (args.estimate_given && o.integrator != model::Integrator::kCvode)
    return Error{"--no-error-estimate applies to --integrator cvode only"};
  // The grids, naming the flags (each is > 0 and finite: checked as the command line was read).
  auto off_grid = [](const char* what, double span, const char* of, double step) {
    return Error{std::string(what) + " (" + format_number(span) + " s) must be a multiple of " + of + " (" +
                 format_number(step) + " s)"};
  };
  if (model::whole_steps(o.sample, o.dt) < 1) return off_grid("--sample", o.sample, "--dt", o.dt);
  if (model::whole_steps(o.duration, o.dt) < 1) return off_grid("--duration", o.duration, "--dt", o.dt);
  // simulate() would stop at the last whole sample; the promise here is a row at the duration.
  if (model::whole_steps(o.duration, o.sample) < 0) return off_grid("--duration", o.duration, "--sample", o.sample);
  // Bounds before allocation: the rows are held in memory (64 bytes each), the steps take time.
  constexpr double kMaxRows = 1e7, kMaxSteps = 1e10;
  if (o.duration / o.sample + 1 > kMaxRows)
    return Error{"--duration (" + format_number(o.duration) + " s) over --sample (" + format_number(o.sample) +
                 " s) is more than " + format_number(kMaxRows) + " rows: a longer --sample or a shorter --duration"};
  if (o.duration / o.dt > kMaxSteps)
    return Error{"--duration (" + format_number(o.duration) + " s) over --dt (" + format_number(o.dt) + " s) is more than " +
                 format_number(kMaxSteps) + " steps: a shorter --duration"};
  // The options alone first (with a stand-in input that is always valid), so that a bad --dt is
  // reported as such and not as every input time failing to be a multiple of it.
  if (auto problems = model::validate(o, {{0.0, 0.0}}); !problems.empty())
    return Error{model::join_problems(problems)};

  auto x0 = parse_x0(args.x0);
  if (!x0) return Error{x0.message()};
  run.x0 = *x0;

  if (args.u_given) {
    run.input = {{0.0, args.u}};
  } else if (args.input_given) {
    auto input = load_input_csv(args.input_path, o.dt);
    if (!input) return Error{input.message()};
    run.input = std::move(*input);
  } else {
    return Error{"give --u VALUE or --input FILE.csv"};
  }

  auto params = load_params(args);
  if (!params) return Error{params.message()};
  run.h = model::coefficients(*params);
  return run;
}

bool finite(const model::State& x) {
  return std::isfinite(x.theta) && std::isfinite(x.alpha) && std::isfinite(x.beta) &&
         std::isfinite(x.dtheta) && std::isfinite(x.dalpha) && std::isfinite(x.dbeta);
}

// Shortest text that reads back as the same double (std::to_chars), so the CSV loses nothing
// and t = 0.03 prints as 0.03 rather than %.17g's 0.029999999999999999.
void append_number(std::string& line, double v) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  line.append(buf, end);
}

void write_csv(std::FILE* f, const std::vector<model::Sample>& samples, std::size_t rows) {
  std::fputs("t,theta,alpha,beta,dtheta,dalpha,dbeta,u\n", f);
  std::string line;
  for (std::size_t i = 0; i < rows; ++i) {
    const model::Sample& s = samples[i];
    line.clear();
    for (double v : {s.t, s.x.theta, s.x.alpha, s.x.beta, s.x.dtheta, s.x.dalpha, s.x.dbeta, s.u}) {
      append_number(line, v);
      line += ',';
    }
    line.back() = '\n';
    std::fputs(line.c_str(), f);
  }
}

// The reference's own error (a second solve, tighter) and RK4's divergence from it at --dt, one
// line on stderr (issue 26): a CVODE run says how far it can be trusted.
int report_reference(const SimRun& run, const std::vector<model::Sample>& reference) {
  auto est = model::estimate_reference_error(run.h, run.x0, run.input, run.options, reference);
  if (!est) {
    report_error(kWho, "error estimate failed: " + est.message());
    return kSimulationFailed;
  }
  model::SimOptions rk4 = run.options;
  rk4.integrator = model::Integrator::kRk4;
  auto rk = model::simulate(run.h, run.x0, run.input, rk4);
  model::DivergenceReport r;
  r.duration = run.options.duration;
  r.reference_estimated = true;
  r.reference = *est;
  if (rk) {
    const model::Divergence d = model::max_divergence(*rk, reference);
    r.max_angle_error = d.angle, r.max_rate_error = d.rate;
    r.reference_judges_rk4 = model::reference_judges(est->error, d, model::DivergenceOptions{}.judge_ratio);
  }
  std::fprintf(stderr, "%s: %s (RK4 at dt %s)\n", kWho, model::describe(r).c_str(), format_number(run.options.dt).c_str());
  return kOk;
}

int run_sim(const SimArgs& args) {
  if (Status s = output_is_not_an_input(args.out_path, "--out", {args.input_path, args.params_path}); !s)
    return report_error(kWho, s.message()), kBadInput;
  auto run = prepare(args);
  if (!run) {
    report_error(kWho, run.message());
    return kBadInput;
  }
  // Everything simulate() validates was checked above, so an error here is CVODE giving up.
  auto samples = model::simulate(run->h, run->x0, run->input, run->options);
  if (!samples) {
    report_error(kWho, "integration failed: " + samples.message());
    return kSimulationFailed;
  }
  // A blow-up is a result, not a crash: the rows up to and including the first non-finite one
  // are written, so that the approach to it can be inspected, and the exit status says so.
  const auto bad = std::find_if(samples->begin(), samples->end(),
                                [](const model::Sample& s) { return !finite(s.x); });
  const std::size_t rows = bad == samples->end() ? samples->size() : bad - samples->begin() + 1;
  const Status written =
      write_output(args.out_path, [&](std::FILE* f) { write_csv(f, *samples, rows); });
  if (!written) {
    report_error(kWho, written.message());
    return kOutputFailed;
  }
  if (bad != samples->end()) {
    report_error(kWho, "state became non-finite by t=" + format_number(bad->t) + " s");
    return kSimulationFailed;
  }
  if (run->options.integrator == model::Integrator::kCvode && !args.no_estimate) return report_reference(*run, *samples);
  return kOk;
}

}  // namespace

void add_sim_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<SimArgs>();
  CLI::App* sim = app.add_subcommand(
      "sim", "Simulate Eq. (6) open loop from a state under a held input; CSV out");
  sim->footer(
      "Output: a header and rows t,theta,alpha,beta,dtheta,dalpha,dbeta,u (angles not wrapped, u "
      "the input held at t), every number as the shortest text that reads back exactly.\n"
      "Exit status: 0 done; 1 the output could not be written; 2 bad input (one line on stderr "
      "says what); 3 the state became non-finite (the rows up to the first non-finite one are "
      "written) or CVODE failed.\n"
      "With --integrator cvode, one line on stderr estimates the reference's own error (a second "
      "solve at tolerances 100x tighter, rtol not below 3e-16) and compares it with RK4 at --dt: "
      "the reference judges RK4 when its error is at least 100x below their difference.");
  sim->add_option("--x0", args->x0,
                  "Initial state theta,alpha,beta,dtheta,dalpha,dbeta [rad, rad/s]; alpha = 0 is "
                  "pendulum 1 up, beta is relative to it. The default is the upright equilibrium "
                  "EP3 (at rest there unless driven)")
      ->capture_default_str();
  CLI::Option* u = sim->add_option("--u", args->u, "Constant arm acceleration theta'' [rad/s^2]")->check(finite_number());
  CLI::Option* input = sim->add_option(
      "--input", args->input_path,
      "Held-input CSV: header with columns u and t (or t_start), any order; each u is held from "
      "its time (a multiple of --dt, the first 0) until the next row's time");
  u->excludes(input);
  // The bounds are model::validate(SimOptions)'s, checked here so that the message names the flag.
  sim->add_option("--duration", args->duration, "Simulated time [s], a multiple of --sample")
      ->required()
      ->check(above(0));
  sim->add_option("--dt", args->dt, "Integration step [s] (RK4; the input grid for CVODE)")
      ->capture_default_str()
      ->check(above(0));
  sim->add_option("--sample", args->sample,
                  "Output period [s], a multiple of --dt that divides the duration; rows at "
                  "t = 0, sample, 2 sample, ... up to and including the duration")
      ->capture_default_str()
      ->check(above(0));
  sim->add_option("--integrator", args->integrator, "rk4 (the paper's) or cvode (the reference)")
      ->check(CLI::IsMember({"rk4", "cvode"}))
      ->capture_default_str();
  CLI::Option* rtol = sim->add_option("--rtol", args->rtol, "CVODE relative tolerance")
                          ->capture_default_str()
                          ->check(above(0));
  CLI::Option* atol = sim->add_option("--atol", args->atol, "CVODE absolute tolerance")
                          ->capture_default_str()
                          ->check(above(0));
  CLI::Option* max_order = sim->add_option("--max-order", args->max_order, "CVODE's highest Adams order (1-12)")
                               ->capture_default_str()
                               ->check(in_range(1, 12));
  CLI::Option* no_estimate =
      sim->add_flag("--no-error-estimate", args->no_estimate,
                    "CVODE without the second, tighter solve that estimates its own error (about half the time)");
  sim->add_option("--params", args->params_path,
                  "Parameter YAML (NAME: value, over the Table 2 defaults)");
  sim->add_option("--set", args->sets,
                  "NAME=VALUE parameter override, after --params; repeatable (e.g. --set c1=0)");
  sim->add_option("--out", args->out_path,
                  "Output CSV (written whole or not at all); default standard output");

  sim->callback([args, u, input, rtol, atol, max_order, no_estimate, &exit_code] {
    args->u_given = u->count() > 0;
    args->input_given = input->count() > 0;
    args->tolerances_given = rtol->count() > 0 || atol->count() > 0 || max_order->count() > 0;
    args->estimate_given = no_estimate->count() > 0;
    exit_code = run_sim(*args);
  });
}

}  // namespace rdip::cli
