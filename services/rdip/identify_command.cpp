#include "identify_command.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "cli/cli.h"
#include "core/json_write.h"
#include "cli/output_file.h"
#include "core/binary_io.h"
#include "core/format.h"
#include "model/params.h"
#include "sysid/dataset.h"
#include "sysid/fit.h"
#include "sysid/fit_quality.h"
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
  sysid::FitQualityOptions quality;
  bool no_fit = false;
  bool fit_lengths = false;   // free l1, l2, L1, R1, r1, r2 within length_bound of their start
  double length_bound = 0.1;
  bool strict = false;        // a fit that does not explain the data is an error (exit 4)
};

constexpr int kModelDoesNotFit = 4;

// The parameters the user gave: --set NAME=... and the keys of --params (a flat `NAME: value` map).
std::set<std::string> given_names(const std::string& params_path, const std::vector<std::string>& sets) {
  std::set<std::string> names;
  for (const auto& s : sets) names.insert(s.substr(0, s.find('=')));
  if (!params_path.empty()) {
    std::ifstream in(params_path);
    for (std::string line; std::getline(in, line);) {
      const auto start = line.find_first_not_of(" \t");
      const auto colon = line.find(':');
      if (start == std::string::npos || line[start] == '#' || colon == std::string::npos) continue;
      std::string key = line.substr(start, colon - start);
      key.erase(key.find_last_not_of(" \t") + 1);
      names.insert(key);
    }
  }
  return names;
}

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out.empty() ? "none" : out;
}

// A number to 8 significant digits, as the report has always had; null where it is not finite.
Json num(double v) { return std::isfinite(v) ? Json(significant(v, 8)) : Json(nullptr); }

void print_pendulum(const char* which, const sysid::PendulumEstimate& e, const char* ixx, const char* c) {
  std::printf("  pendulum %s: zeta1 %.6g 1/s^2, zeta2 %.4g +- %.2g 1/s  ->  %s %.6g kg m^2, %s %.4g N m s  "
              "(residual %.3g of %.3g rad/s^2 rms, condition %.3g, %zu samples)\n",
              which, e.zeta1, e.zeta2, e.zeta2_std, ixx, e.Ixx, c, e.c, e.residual_rms, e.target_rms, e.condition,
              e.samples);
}

Json pendulum_json(const sysid::PendulumEstimate& e) {
  return {{"zeta1", num(e.zeta1)},         {"zeta2", num(e.zeta2)},   {"zeta2_std", num(e.zeta2_std)},
          {"Ixx", num(e.Ixx)},             {"c", num(e.c)},           {"residual_rms", num(e.residual_rms)},
          {"target_rms", num(e.target_rms)}, {"condition", num(e.condition)}, {"samples", e.samples}};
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
  const std::set<std::string> given = given_names(a.params_path, a.sets);
  if (a.fit_lengths)
    for (const auto& f : sysid::length_parameters(table2, a.length_bound)) a.fit.free.push_back(f);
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
  std::vector<sysid::Recording> raw;
  for (const auto& path : a.recordings) {
    auto r = sysid::read_csv(path);
    if (!r) return report_error(kWho, r.message()), kBadInput;
    auto d = sysid::make_dataset(*r, path, a.derivatives);
    if (!d) return report_error(kWho, d.message()), kBadInput;
    std::printf("%s: %.2f s at %.4g kHz, excitation: %s\n", path.c_str(), d->t.back(), 1e-3 / d->dt, r->excitation.c_str());
    data.push_back(std::move(*d));
    raw.push_back(std::move(*r));
  }
  // Where every parameter comes from (issue 26): given, fitted, or held at its start.
  const std::string start_label = a.params_path.empty() ? "Table 2" : "start";
  auto fitted_here = [&](const std::string& n) {
    return !a.no_fit && std::any_of(a.fit.free.begin(), a.fit.free.end(), [&](const auto& f) { return f.name == n; });
  };
  auto from_least_squares = [](const std::string& n) { return n == "Ixx1" || n == "Ixx2" || n == "c1" || n == "c2"; };
  std::vector<std::string> given_list, fitted_list, held_list;
  for (const auto& f : model::param_fields()) {
    const std::string n(f.name);
    if (fitted_here(n) || (a.no_fit && from_least_squares(n))) fitted_list.push_back(n);
    else if (given.count(n)) given_list.push_back(n);
    else if (f.kind != model::FieldKind::kGravity) held_list.push_back(n);
  }
  auto source = [&](const std::string& n) {
    if (std::find(fitted_list.begin(), fitted_list.end(), n) != fitted_list.end()) return std::string(a.no_fit ? "least squares" : "fitted");
    if (given.count(n)) return std::string("given");
    return "held at " + start_label;
  };
  std::printf("derivatives: 2nd-order Butterworth low-pass at %.4g Hz run forward and backward, then central differences\n",
              a.derivatives.cutoff_hz);

  auto ls = sysid::identify_least_squares(data, table2, a.ls);
  if (!ls) return report_error(kWho, ls.message()), kSimulationFailed;
  std::vector<std::string> ls_inputs;
  for (const char* n : {"M1", "M2", "l1", "l2", "L1"})
    ls_inputs.push_back(std::string(n) + (given.count(n) ? " given" : " at " + start_label) +
                        (fitted_here(n) ? " (fitted next)" : ""));
  std::printf("least squares, Eqs. (7)-(12), on the free swing (arm at rest), with %s:\n", joined(ls_inputs).c_str());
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
  std::optional<sysid::FitQuality> quality;
  if (fit) {
    quality = sysid::assess_fit(fit->error_final, sysid::measurement_floor(raw, data), a.quality);
    std::printf("  the encoders explain %.3g, %.3g mrad (step %.3g, %.3g; noise %.3g, %.3g mrad rms): the fit's error is "
                "%.3g and %.3g times that\n",
                1e3 * quality->floor.alpha(), 1e3 * quality->floor.beta(), 1e3 * quality->floor.alpha_step,
                1e3 * quality->floor.beta_step, 1e3 * quality->floor.alpha_noise, 1e3 * quality->floor.beta_noise,
                quality->alpha_ratio, quality->beta_ratio);
    if (!quality->fits) {
      std::printf("WARNING: %s\n", quality->warning.c_str());
      report_error(kWho, "warning: " + quality->warning);
    }
  }
  const bool misfit = quality && !quality->fits;
  std::printf("given: %s\n%s: %s\nheld at %s: %s\n", joined(given_list).c_str(), a.no_fit ? "least squares" : "fitted",
              joined(fitted_list).c_str(), start_label.c_str(), joined(held_list).c_str());
  std::printf("\n%-6s %-14s %14s %14s %14s %9s  %s\n", "param", "source", start_label.c_str(), "least squares", "fitted",
              "moved", !fit ? "" : misfit ? "relative std (NOT a determination: the model does not fit)"
                                          : "determined by the data (relative std)");
  Json rows = Json::array();
  for (const auto& f : model::param_fields()) {
    const double v0 = table2.*f.member, v1 = ls->params.*f.member, v2 = result.*f.member;
    const sysid::ParameterIdentifiability* id = nullptr;
    if (ident)
      for (const auto& p : ident->parameters)
        if (p.name == f.name) id = &p;
    const bool changed = v0 != v1 || v0 != v2 || id;
    if (!changed) continue;
    const double moved = v0 != 0 ? 100 * (v2 - v0) / std::abs(v0) : 0;
    const bool determined = id && id->determined && !misfit;
    const std::string verdict = !id ? "" : misfit ? "(" + format_number(id->relative_std, 2) + ")"
                                                  : std::string(determined ? "yes" : "no ") + " (" + format_number(id->relative_std, 2) + ")";
    const std::string from = source(std::string(f.name));
    std::printf("%-6s %-14s %14.6g %14.6g %14.6g %+8.1f%%  %s\n", std::string(f.name).c_str(), from.c_str(), v0, v1, v2,
                moved, verdict.c_str());
    Json row = {{"name", std::string(f.name)}, {"source", from},  {"start", num(v0)},
                {"least_squares", num(v1)},     {"fitted", num(v2)}, {"moved_percent", num(moved)}};
    if (id) row["relative_std"] = num(id->relative_std), row["determined"] = determined;
    rows.push_back(std::move(row));
  }
  Json dirs = Json::array();
  if (ident && !ident->undetermined.empty()) {
    std::printf("\ncombinations the data does not determine (relative singular value):\n");
    for (const auto& d : ident->undetermined) {
      std::printf("  %.2g:", d.singular_value);
      Json combo = Json::array();
      for (const auto& [n, w] : d.combination) {
        std::printf(" %+.2f %s", w, n.c_str());
        combo.push_back({n, num(w)});
      }
      std::printf("\n");
      dirs.push_back({{"singular_value", num(d.singular_value)}, {"combination", std::move(combo)}});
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
  if (misfit && a.strict) {
    std::printf("\n--strict: %s not written (the model does not fit)\n", a.out.c_str());
  } else {
    if (auto s = write_file_atomically(a.out, {yaml.begin(), yaml.end()}); !s) return report_error(kWho, s.message()), kOutputFailed;
    std::printf("\nwrote %s\n", a.out.c_str());
  }
  if (!a.report.empty()) {
    Json r;
    r["recordings"] = a.recordings;
    r["filter_cutoff_hz"] = num(a.derivatives.cutoff_hz);
    r["start"] = start_label;
    r["least_squares"] = {{"pendulum1", pendulum_json(ls->pendulum1)}, {"pendulum2", pendulum_json(ls->pendulum2)}};
    r["given"] = given_list;
    r["fitted"] = fitted_list;
    r["held"] = held_list;
    if (quality) {
      r["model_fits"] = quality->fits;
      r["fit_warning"] = quality->fits ? Json(nullptr) : Json(quality->warning);
      r["floor"] = {{"alpha", num(quality->floor.alpha())}, {"beta", num(quality->floor.beta())},
                    {"alpha_ratio", num(quality->alpha_ratio)}, {"beta_ratio", num(quality->beta_ratio)}};
    }
    if (fit) {
      r["fit"] = {{"iterations", fit->iterations},
                  {"residuals", fit->residuals},
                  {"segment_s", num(a.fit.segment)},
                  {"cost_start", num(fit->cost_start)},
                  {"cost_final", num(fit->cost_final)},
                  {"rms_alpha_start", num(fit->error_start.rms_alpha)},
                  {"rms_beta_start", num(fit->error_start.rms_beta)},
                  {"rms_alpha_final", num(fit->error_final.rms_alpha)},
                  {"rms_beta_final", num(fit->error_final.rms_beta)},
                  {"termination", fit->termination}};
      r["singular_values"] = Json::array();
      for (const double sv : ident->singular_values) r["singular_values"].push_back(num(sv));
      r["undetermined"] = std::move(dirs);
    }
    r["parameters"] = std::move(rows);
    r["output"] = misfit && a.strict ? Json(nullptr) : Json(a.out);
    const std::string j = json_text(r) + "\n";
    if (auto s = write_file_atomically(a.report, {j.begin(), j.end()}); !s) return report_error(kWho, s.message()), kOutputFailed;
    std::printf("wrote %s\n", a.report.c_str());
  }
  return misfit && a.strict ? kModelDoesNotFit : kOk;
}

}  // namespace

void add_identify_command(CLI::App& app, int& exit_code) {
  auto a = std::make_shared<IdentifyArgs>();
  CLI::App* c = app.add_subcommand("identify", "Identify the model's parameters from rig recordings (paper §2.2)");
  c->footer("Exit status: 0 done; 2 bad input (options, recordings); 3 identification failed; 1 output not written; "
            "4 with --strict, the fit does not explain the data (its error more than --max-floor-ratio times what the "
            "encoders' resolution and noise explain; the report is written, --out is not).");
  c->add_option("recordings", a->recordings, "Recording files (CSV, rdip record)")->required();
  c->add_option("--out", a->out, "Parameter YAML to write")->required();
  c->add_option("--report", a->report, "Report JSON to write");
  c->add_option("--params", a->params_path, "Measured masses and lengths, and the starting point (default: Table 2)");
  c->add_option("--set", a->sets, "NAME=VALUE: a measured value; repeatable");
  c->add_option("--fix", a->fix, "Keep this parameter at its start value in the fit; repeatable");
  c->add_flag("--no-fit", a->no_fit, "Least squares only (no trajectory fit)");
  c->add_flag("--fit-lengths", a->fit_lengths,
              "Fit the lengths too (l1, l2, L1, R1, r1, r2), each within --length-bound of its given or Table 2 value");
  c->add_option("--length-bound", a->length_bound, "With --fit-lengths: the bound, a fraction of each length")
      ->capture_default_str()
      ->check(interval(0, 1, "()"));
  c->add_option("--max-floor-ratio", a->quality.max_floor_ratio,
                "A fit error above this many times what the encoders explain is a misfit (a warning; exit 4 with --strict)")
      ->capture_default_str()
      ->check(above(1));
  c->add_flag("--strict", a->strict, "A fit that does not explain the data is an error: exit 4, --out not written");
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
    for (const char* name : {"--fix", "--segment", "--max-iterations", "--fit-lengths", "--length-bound", "--strict"})
      if (a->no_fit && c->get_option(name)->count() > 0) {
        report_error(kWho, std::string(name) + " takes effect only with the fit (drop --no-fit)");
        exit_code = kBadInput;
        return;
      }
    if (!a->fit_lengths && c->get_option("--length-bound")->count() > 0) {
      report_error(kWho, "--length-bound takes effect only with --fit-lengths");
      exit_code = kBadInput;
      return;
    }
    exit_code = run_identify(*a);
  });
}

}  // namespace rdip::cli
