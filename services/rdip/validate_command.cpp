#include "validate_command.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "cli/cli.h"
#include "core/binary_io.h"
#include "core/format.h"
#include "gnuplot.h"
#include "core/json_write.h"
#include "model/params.h"
#include "sysid/dataset.h"
#include "sysid/validation.h"

namespace rdip::cli {

namespace {

constexpr const char* kWho = "rdip validate";
constexpr int kAboveBound = 4;

struct ValidateArgs {
  std::string params, recording, out_dir;
  double segment = 2.0;
  double max_rms = -1;  // exit 4 when the open-loop rms error of alpha or beta exceeds this [rad]
  sysid::DerivativeOptions derivatives;
};

void plot(const std::filesystem::path& dir, const std::string& title) {
  const auto script = dir / "validate.gp";
  std::ofstream gp(script);
  const std::string csv = (dir / "validate.csv").string();
  gp << "set terminal pngcairo size 900,700 font ',10'\n"
     << "set output '" << (dir / "validate.png").string() << "'\n"
     << "set datafile separator ','\nset key top right\nset grid\n"
     << "set multiplot layout 3,1 title \"" << title << " (solid: measured, dashed: simulated)\"\n"
     << "set ylabel 'alpha [rad]'\nplot '" << csv << "' using 1:4 with lines lw 1.5 lc rgb '#1f77b4' title 'measured', "
     << "'' using 1:5 with lines dt 2 lw 1.5 lc rgb '#d62728' title 'simulated'\n"
     << "set ylabel 'beta [rad]'\nplot '" << csv << "' using 1:6 with lines lw 1.5 lc rgb '#1f77b4' title 'measured', "
     << "'' using 1:7 with lines dt 2 lw 1.5 lc rgb '#d62728' title 'simulated'\n"
     << "set xlabel 't [s]'\nset ylabel \"u = theta'' [rad/s^2]\"\nplot '" << csv
     << "' using 1:3 with lines lc rgb '#2ca02c' title 'arm acceleration (measured)'\n"
     << "unset multiplot\n";
  gp.close();
  run_gnuplot(script.string(), kWho, (dir / "validate.png").string());
}

int run_validate(const ValidateArgs& a) {
  auto p = model::load_params_yaml(a.params);
  if (!p) return report_error(kWho, p.message()), kBadInput;
  auto r = sysid::read_csv(a.recording);
  if (!r) return report_error(kWho, r.message()), kBadInput;
  auto d = sysid::make_dataset(*r, a.recording, a.derivatives);
  if (!d) return report_error(kWho, d.message()), kBadInput;
  auto v = sysid::validate_model(*d, *p, a.segment);
  if (!v) return report_error(kWho, v.message()), kSimulationFailed;
  std::printf("%s with %s (%.2f s, excitation: %s)\n", a.recording.c_str(), a.params.c_str(), d->t.back(),
              r->excitation.c_str());
  std::printf("open loop over the whole recording: rms error alpha %.4g rad, beta %.4g rad; max %.4g, %.4g rad\n",
              v->open_loop.rms_alpha, v->open_loop.rms_beta, v->open_loop.max_alpha, v->open_loop.max_beta);
  if (a.segment > 0)
    std::printf("restarted every %.3g s (as the fit): rms error alpha %.4g rad, beta %.4g rad; max %.4g, %.4g rad\n",
                a.segment, v->segmented.rms_alpha, v->segmented.rms_beta, v->segmented.max_alpha, v->segmented.max_beta);
  if (!a.out_dir.empty()) {
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::create_directories(a.out_dir, ec);
    const fs::path dir(a.out_dir);
    std::string csv = "t,theta,u,alpha_measured,alpha_simulated,beta_measured,beta_simulated\n";
    char row[200];
    for (std::size_t k = 0; k < v->t.size(); ++k) {
      std::snprintf(row, sizeof row, "%.4f,%.7g,%.7g,%.7g,%.7g,%.7g,%.7g\n", v->t[k], v->theta[k], v->u[k],
                    v->alpha_measured[k], v->alpha_simulated[k], v->beta_measured[k], v->beta_simulated[k]);
      csv += row;
    }
    // Numbers to 10 significant digits, as they always had.
    const auto e = [](const sysid::TrajectoryError& x) {
      return Json{{"rms_alpha", significant(x.rms_alpha, 10)}, {"rms_beta", significant(x.rms_beta, 10)},
                  {"max_alpha", significant(x.max_alpha, 10)}, {"max_beta", significant(x.max_beta, 10)}};
    };
    Json j;
    j["params"] = a.params;
    j["recording"] = a.recording;
    j["duration_s"] = significant(d->t.back(), 10);
    j["open_loop"] = e(v->open_loop);
    j["segment_s"] = significant(a.segment, 10);
    j["segmented"] = e(v->segmented);
    std::string json = json_text(j) + "\n";
    for (auto [name, text] : {std::pair{"validate.csv", &csv}, {"validate.json", &json}})
      if (auto s = write_file_atomically((dir / name).string(), {text->begin(), text->end()}); !s)
        return report_error(kWho, s.message()), kOutputFailed;
    plot(dir, fs::path(a.recording).filename().string() + " with " + fs::path(a.params).filename().string());
    std::printf("wrote %s/validate.csv, validate.json, validate.png\n", a.out_dir.c_str());
  }
  if (a.max_rms >= 0 && std::max(v->open_loop.rms_alpha, v->open_loop.rms_beta) > a.max_rms) {
    report_error(kWho, "open-loop rms error above --max-rms " + format_number(a.max_rms) + " rad");
    return kAboveBound;
  }
  return kOk;
}

}  // namespace

void add_validate_command(CLI::App& app, int& exit_code) {
  auto a = std::make_shared<ValidateArgs>();
  CLI::App* c = app.add_subcommand("validate", "Compare a parameter file's open-loop simulation with a recording (Fig. 3)");
  c->footer("Exit status: 0 done; 2 bad input; 3 the simulation failed; 1 output not written; 4 above --max-rms.");
  c->add_option("params", a->params, "Parameter YAML (rdip identify --out)")->required();
  c->add_option("recording", a->recording, "Recording (CSV, rdip record)")->required();
  c->add_option("--out-dir", a->out_dir, "Write validate.png, validate.csv and validate.json here");
  c->add_option("--segment", a->segment, "Also report the error restarted every this many seconds (0: off)")
      ->capture_default_str();
  c->add_option("--cutoff-hz", a->derivatives.cutoff_hz, "Low-pass corner before differentiating [Hz]")->capture_default_str();
  c->add_option("--max-rms", a->max_rms, "Exit 4 when the open-loop rms error of alpha or beta exceeds this [rad]")
      ->check(finite_at_least(0.0));
  c->callback([a, &exit_code] { exit_code = run_validate(*a); });
}

}  // namespace rdip::cli
