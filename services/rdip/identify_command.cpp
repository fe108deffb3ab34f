#include "identify_command.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "cli.h"
#include "core/json_text.h"
#include "output_file.h"
#include "core/binary_io.h"
#include "core/format.h"
#include "model/params.h"
#include "sysid/dataset.h"
#include "sysid/fit.h"
#include "sysid/identifiability.h"
#include "sysid/least_squares.h"

namespace rdip::cli {

namespace {

constexpr const char* kWho = "rdip identify";

struct IdentifyArgs {
  std::vector<std::string> recordings;
  std::string out;         // parameter YAML
  std::string report;      // report JSON
  std::string params_path;  // measured values and the CAD starting point (default: Table 2)
  std::vector<std::string> sets;
  std::vector<std::string> fix;  // leave these out of the fit
  sysid::DerivativeOptions derivatives;
  sysid::LeastSquaresOptions ls;
  sysid::FitOptions fit;
  sysid::IdentifiabilityOptions ident;
  bool no_fit = false;
};

std::string num(double v) { return std::isfinite(v) ? format_number(v, 8) : "null"; }

void print_pendulum(const char* which, const sysid::PendulumEstimate& e, const char* ixx, const char* c) {
  std::printf("  pendulum %s: zeta1 %.6g 1/s^2, zeta2 %.4g +- %.2g 1/s  ->  %s %.6g kg m^2, %s %.4g N m s  "
              "(residual %.3g of %.3g rad/s^2 rms, condition %.3g, %zu samples)\n",
              which, e.zeta1, e.zeta2, e.zeta2_std, ixx, e.Ixx, c, e.c, e.residual_rms, e.target_rms, e.condition,
              e.samples);
}

std::string pendulum_json(const sysid::PendulumEstimate& e) {
  return "{\"zeta1\": " + num(e.zeta1) + ", \"zeta2\": " + num(e.zeta2) + ", \"zeta2_std\": " + num(e.zeta2_std) +
         ", \"Ixx\": " + num(e.Ixx) + ", \"c\": " + num(e.c) + ", \"residual_rms\": " + num(e.residual_rms) +
         ", \"target_rms\": " + num(e.target_rms) + ", \"condition\": " + num(e.condition) +
         ", \"samples\": " + std::to_string(e.samples) + "}";
}

int run_identify(IdentifyArgs a) {
  std::vector<std::string> inputs = a.recordings;
  inputs.push_back(a.params_path);
  for (const auto& [out, option] : {std::pair{a.out, "--out"}, std::pair{a.report, "--report"}})
    if (Status s = output_is_not_an_input(out, option, inputs); !s) return report_error(kWho, s.message()), kBadInput;
  if (!a.report.empty() && std::filesystem::weakly_canonical(a.report) == std::filesystem::weakly_canonical(a.out))
    return report_error(kWho, "--out and --report name one file: give two"), kBadInput;
  // The paper's values (CAD and identified), or the user's measured file and values.
  auto measured = model::params_from_options(a.params_path, a.sets);
  if (!measured) return report_error(kWho, measured.message()), kBadInput;
  const model::Params table2 = *measured;
  if (auto p = model::validate(table2); !p.empty()) return report_error(kWho, join_problems(p)), kBadInput;
  for (const auto& name : a.fix) {
    auto it = std::find_if(a.fit.free.begin(), a.fit.free.end(), [&](const auto& f) { return f.name == name; });
    if (it == a.fit.free.end()) {
      std::string names;
      for (const auto& f : a.fit.free) names += (names.empty() ? "" : ", ") + f.name;
      return report_error(kWho, "--fix " + name + ": not a fitted parameter (" + names + ")"), kBadInput;
    }
    a.fit.free.erase(it);
  }
  if (auto p = a.fit.validate(table2); !p.empty() && !a.no_fit) return report_error(kWho, join_problems(p)), kBadInput;

  std::vector<sysid::Dataset> data;
  for (const auto& path : a.recordings) {
    auto r = sysid::read_csv(path);
    if (!r) return report_error(kWho, r.message()), kBadInput;
    auto d = sysid::make_dataset(*r, path, a.derivatives);
    if (!d) return report_error(kWho, d.message()), kBadInput;
    std::printf("%s: %.2f s at %.4g kHz, excitation: %s\n", path.c_str(), d->t.back(), 1e-3 / d->dt, r->excitation.c_str());
    data.push_back(std::move(*d));
  }
  std::printf("derivatives: 2nd-order Butterworth low-pass at %.4g Hz run forward and backward, then central differences\n",
              a.derivatives.cutoff_hz);

  auto ls = sysid::identify_least_squares(data, table2, a.ls);
  if (!ls) return report_error(kWho, ls.message()), kSimulationFailed;
  std::printf("least squares, Eqs. (7)-(12), on the free swing (arm at rest); M, l and L1 given:\n");
  print_pendulum("1", ls->pendulum1, "Ixx1", "c1");
  print_pendulum("2", ls->pendulum2, "Ixx2", "c2");

  model::Params result = ls->params;
  std::optional<sysid::FitResult> fit;
  std::optional<sysid::IdentifiabilityReport> ident;
  if (!a.no_fit) {
    auto f = sysid::fit_trajectories(data, ls->params, a.fit);
    if (!f) return report_error(kWho, f.message()), kSimulationFailed;
    fit = std::move(*f);
    result = fit->fitted;
    std::vector<std::string> names;
    std::vector<double> values;
    for (const auto& fp : a.fit.free) {
      names.push_back(fp.name);
      values.push_back(fit->fitted.*(model::find_field(fp.name)->member));
    }
    ident = sysid::identifiability(fit->jacobian, fit->residuals, names, values, fit->scales,
                                   std::sqrt(2 * fit->cost_final / static_cast<double>(fit->residuals)), a.ident);
    std::printf("trajectory fit (Ceres, %zu residuals, segments of %.3g s, Table 1 bounds): %d iterations\n  %s\n",
                fit->residuals, a.fit.segment, fit->iterations, fit->termination.c_str());
    std::printf("  rms error alpha, beta: start %.3g, %.3g mrad -> fitted %.3g, %.3g mrad\n",
                1e3 * fit->error_start.rms_alpha, 1e3 * fit->error_start.rms_beta, 1e3 * fit->error_final.rms_alpha,
                1e3 * fit->error_final.rms_beta);
  }

  const std::string start_label = a.params_path.empty() ? "Table 2" : "start";
  std::printf("\n%-6s %14s %14s %14s %9s  %s\n", "param", start_label.c_str(), "least squares", "fitted", "moved",
              fit ? "determined by the data (relative std)" : "");
  std::string rows;
  for (const auto& f : model::param_fields()) {
    const double v0 = table2.*f.member, v1 = ls->params.*f.member, v2 = result.*f.member;
    const sysid::ParameterIdentifiability* id = nullptr;
    if (ident)
      for (const auto& p : ident->parameters)
        if (p.name == f.name) id = &p;
    const bool changed = v0 != v1 || v0 != v2 || id;
    if (!changed) continue;
    const double moved = v0 != 0 ? 100 * (v2 - v0) / std::abs(v0) : 0;
    std::printf("%-6s %14.6g %14.6g %14.6g %+8.1f%%  %s\n", std::string(f.name).c_str(), v0, v1, v2, moved,
                id ? (std::string(id->determined ? "yes" : "no ") + " (" + format_number(id->relative_std, 2) + ")").c_str()
                   : "");
    rows += std::string(rows.empty() ? "" : ",\n") + "    {\"name\": " + json_string(std::string(f.name)) +
            ", \"start\": " + num(v0) + ", \"least_squares\": " + num(v1) + ", \"fitted\": " + num(v2) +
            ", \"moved_percent\": " + num(moved) +
            (id ? ", \"relative_std\": " + num(id->relative_std) + ", \"determined\": " + (id->determined ? "true" : "false")
                : std::string()) +
            "}";
  }
  std::string dirs;
  if (ident && !ident->undetermined.empty()) {
    std::printf("\ncombinations the data does not determine (relative singular value):\n");
    for (const auto& d : ident->undetermined) {
      std::printf("  %.2g:", d.singular_value);
      std::string combo;
      for (const auto& [n, w] : d.combination) {
        std::printf(" %+.2f %s", w, n.c_str());
        combo += std::string(combo.empty() ? "" : ", ") + "[" + json_string(n) + ", " + num(w) + "]";
      }
      std::printf("\n");
      dirs += std::string(dirs.empty() ? "" : ", ") + "{\"singular_value\": " + num(d.singular_value) +
              ", \"combination\": [" + combo + "]}";
    }
  }
  if (fit && !fit->at_bound.empty()) {
    std::printf("at a Table 1 bound:");
    for (const auto& n : fit->at_bound) std::printf(" %s", n.c_str());
    std::printf("\n");
  }

  std::string yaml = "# rdip identify: " + std::string(fit ? "trajectory fit" : "least squares") + " from";
  for (const auto& r : a.recordings) yaml += " " + r;
  yaml += "\n" + model::to_yaml(result);
  if (auto s = write_file_atomically(a.out, {yaml.begin(), yaml.end()}); !s) return report_error(kWho, s.message()), kOutputFailed;
  std::printf("\nwrote %s\n", a.out.c_str());
  if (!a.report.empty()) {
    std::string j = "{\n  \"recordings\": [";
    for (std::size_t i = 0; i < a.recordings.size(); ++i) j += (i ? ", " : "") + json_string(a.recordings[i]);
    j += "],\n  \"filter_cutoff_hz\": " + num(a.derivatives.cutoff_hz) + ",\n  \"start\": " + json_string(start_label) +
         ",\n  \"least_squares\": {\"pendulum1\": " + pendulum_json(ls->pendulum1) +
         ", \"pendulum2\": " + pendulum_json(ls->pendulum2) + "},\n";
    if (fit) {
      j += "  \"fit\": {\"iterations\": " + std::to_string(fit->iterations) + ", \"residuals\": " +
           std::to_string(fit->residuals) + ", \"segment_s\": " + num(a.fit.segment) + ", \"cost_start\": " +
           num(fit->cost_start) + ", \"cost_final\": " + num(fit->cost_final) + ", \"rms_alpha_start\": " +
           num(fit->error_start.rms_alpha) + ", \"rms_beta_start\": " + num(fit->error_start.rms_beta) +
           ", \"rms_alpha_final\": " + num(fit->error_final.rms_alpha) + ", \"rms_beta_final\": " +
           num(fit->error_final.rms_beta) + ", \"termination\": " + json_string(fit->termination) + "},\n";
      j += "  \"singular_values\": [";
      for (std::size_t i = 0; i < ident->singular_values.size(); ++i) j += (i ? ", " : "") + num(ident->singular_values[i]);
      j += "],\n  \"undetermined\": [" + dirs + "],\n";
    }
    j += "  \"parameters\": [\n" + rows + "\n  ],\n  \"output\": " + json_string(a.out) + "\n}\n";
    if (auto s = write_file_atomically(a.report, {j.begin(), j.end()}); !s) return report_error(kWho, s.message()), kOutputFailed;
    std::printf("wrote %s\n", a.report.c_str());
  }
  return kOk;
}

}  // namespace

void add_identify_command(CLI::App& app, int& exit_code) {
  auto a = std::make_shared<IdentifyArgs>();
  CLI::App* c = app.add_subcommand("identify", "Identify the model's parameters from rig recordings (paper §2.2)");
  c->footer("Exit status: 0 done; 2 bad input (options, recordings); 3 identification failed; 1 output not written.");
  c->add_option("recordings", a->recordings, "Recording files (CSV, rdip record)")->required();
  c->add_option("--out", a->out, "Parameter YAML to write")->required();
  c->add_option("--report", a->report, "Report JSON to write");
  c->add_option("--params", a->params_path, "Measured masses and lengths, and the starting point (default: Table 2)");
  c->add_option("--set", a->sets, "NAME=VALUE: a measured value; repeatable");
  c->add_option("--fix", a->fix, "Keep this parameter at its start value in the fit; repeatable");
  c->add_flag("--no-fit", a->no_fit, "Least squares only (no trajectory fit)");
  // The bounds of sysid::DerivativeOptions and FitOptions (the cutoff's upper one, below Nyquist,
  // depends on the recording), checked here so that the message names the flag.
  c->add_option("--cutoff-hz", a->derivatives.cutoff_hz, "Low-pass corner before differentiating [Hz] (0: no filter)")
      ->capture_default_str()
      ->check(finite_at_least(0));
  c->add_option("--segment", a->fit.segment, "Fit: simulated segment length [s]")
      ->capture_default_str()
      ->check(above(0.02));
  c->add_option("--max-iterations", a->fit.max_iterations, "Fit: Ceres iterations")
      ->capture_default_str()
      ->check(finite_at_least(0));
  c->add_option("--threshold", a->ident.threshold, "Relative standard error below which a parameter counts as determined")
      ->capture_default_str()
      ->check(above(0));
  c->callback([a, c, &exit_code] {
    // The fit's options with --no-fit are refused, not ignored.
    for (const char* name : {"--fix", "--segment", "--max-iterations"})
      if (a->no_fit && c->get_option(name)->count() > 0) {
        report_error(kWho, std::string(name) + " takes effect only with the fit (drop --no-fit)");
        exit_code = kBadInput;
        return;
      }
    exit_code = run_identify(*a);
  });
}

}  // namespace rdip::cli
