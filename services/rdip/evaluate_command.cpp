#include "evaluate_command.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "cli.h"
#include "gnuplot.h"
#include "core/binary_io.h"
#include "eval/evaluator.h"
#include "model/params.h"

namespace rdip::cli {

namespace {

constexpr const char* kWho = "rdip evaluate";
constexpr int kBelowBar = 4;

struct EvaluateArgs {
  std::string policy;
  std::string out_dir;
  eval::EvalOptions eval;
  std::string params_path;
  std::vector<std::string> sets;
  double min_success = -1;  // fail (exit 4) below this success rate in any of the 16 cells
  double min_reward = -1;   // fail (exit 4) below this mean reward
};

const char* kNames[4] = {"EP0 down-down", "EP1 down-up", "EP2 up-down", "EP3 up-up"};

void print_report(const eval::EvalReport& r) {
  std::printf("success rate, from (rows) to (columns):\n%16s", "");
  for (int j = 0; j < 4; ++j) std::printf("%15s", kNames[j]);
  std::printf("\n");
  for (int i = 0; i < 4; ++i) {
    std::printf("%16s", kNames[i]);
    for (int j = 0; j < 4; ++j) std::printf("%15.2f", r.matrix[i][j].rate());
    std::printf("\n");
  }
  std::printf("worst transition %.2f, worst hold %.2f\n", r.worst_transition_rate(), r.worst_hold_rate());
  std::printf("mean episode reward over %d Eq. (15) episodes: %.1f (paper: 897)\n", r.reward_episodes, r.mean_reward);
  std::printf("recovery (alpha', beta' impulse):");
  for (int e = 0; e < 4; ++e) std::printf("  EP%d %.2f/%.2f", e, r.recovery[e][0].rate(), r.recovery[e][1].rate());
  std::printf("\n");
}

// The heat map, drawn by gnuplot from matrix.csv. A missing gnuplot is a warning, not an error.
void plot_heatmap(const std::filesystem::path& dir) {
  const auto script = dir / "heatmap.gp";
  std::ofstream gp(script);
  gp << "set terminal pngcairo size 640,560 font ',11'\n"
     << "set output '" << (dir / "heatmap.png").string() << "'\n"
     << "set title 'Transition success rate (from row to column)'\n"
     << "set xlabel 'target'\nset ylabel 'start'\n"
     << "set xtics ('EP0' 0, 'EP1' 1, 'EP2' 2, 'EP3' 3)\nset ytics ('EP0' 0, 'EP1' 1, 'EP2' 2, 'EP3' 3)\n"
     << "set yrange [3.5:-0.5]\nset xrange [-0.5:3.5]\nset cbrange [0:1]\n"
     << "set palette defined (0 '#b2182b', 0.5 '#f7f7f7', 1 '#2166ac')\n"
     << "plot '" << (dir / "matrix.csv").string() << "' using 1:2:3 with image notitle, "
     << "'' using 1:2:(sprintf('%.2f', $3)) with labels notitle\n";
  gp.close();
  run_gnuplot(script.string(), kWho, "heatmap.png");
}

int run_evaluate(EvaluateArgs a) {
  auto policy = tqc::Policy::load(a.policy);
  if (!policy) {
    report_error(kWho, policy.message());
    return kBadInput;
  }
  if (!a.params_path.empty()) {
    auto p = model::load_params_yaml(a.params_path);
    if (!p) {
      report_error(kWho, p.message());
      return kBadInput;
    }
    a.eval.env.params = *p;
  }
  for (const auto& s : a.sets)
    if (auto st = model::set_param(a.eval.env.params, s); !st) {
      report_error(kWho, st.message());
      return kBadInput;
    }
  auto report = eval::evaluate(*policy, a.eval);
  if (!report) {
    report_error(kWho, report.message());
    return kBadInput;
  }
  print_report(*report);
  if (!a.out_dir.empty()) {
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::create_directories(a.out_dir, ec);
    const fs::path dir(a.out_dir);
    const std::string json = report->to_json(a.eval, a.policy);
    std::string csv = "# from to success_rate\n";
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) csv += std::to_string(j) + " " + std::to_string(i) + " " + std::to_string(report->matrix[i][j].rate()) + "\n";
    for (auto [name, text] : {std::pair{"report.json", &json}, {"matrix.csv", &csv}})
      if (auto s = write_file_atomically((dir / name).string(), {text->begin(), text->end()}); !s) {
        report_error(kWho, s.message());
        return kOutputFailed;
      }
    plot_heatmap(dir);
    std::printf("wrote %s/report.json, matrix.csv, heatmap.png\n", a.out_dir.c_str());
  }
  const bool below = (a.min_success >= 0 && std::min(report->worst_transition_rate(), report->worst_hold_rate()) < a.min_success) ||
                     (a.min_reward >= 0 && report->mean_reward < a.min_reward);
  if (below) {
    report_error(kWho, "below the bar (--min-success / --min-reward)");
    return kBelowBar;
  }
  return kOk;
}

}  // namespace

void add_evaluate_command(CLI::App& app, int& exit_code) {
  auto a = std::make_shared<EvaluateArgs>();
  CLI::App* c = app.add_subcommand("evaluate", "Evaluate an exported policy: transition matrix, mean reward, recovery");
  c->footer("Exit status: 0 done; 2 bad input; 1 the report could not be written; 4 below --min-success or --min-reward.");
  c->add_option("policy", a->policy, "Exported policy file (.rdpol)")->required();
  c->add_option("--out-dir", a->out_dir, "Write report.json, matrix.csv and heatmap.png here");
  c->add_option("--trials", a->eval.trials, "Trials per transition, hold and recovery case")->capture_default_str();
  c->add_option("--reward-episodes", a->eval.reward_episodes, "Eq. (15) episodes for the mean reward")->capture_default_str();
  c->add_option("--seed", a->eval.seed, "Seed of the start perturbations and episodes")->capture_default_str();
  c->add_option("--angle-tol", a->eval.tolerance.angle, "Success: |wrapped angle error| [rad]")->capture_default_str();
  c->add_option("--rate-tol", a->eval.tolerance.rate, "Success: |alpha'|, |beta'| [rad/s]")->capture_default_str();
  c->add_option("--max-arm-speed", a->eval.env.limits.max_arm_speed, "Arm speed limit that fails a trial [rad/s]")->capture_default_str();
  c->add_option("--params", a->params_path, "Model parameter YAML (robustness: evaluate off the training model)");
  c->add_option("--set", a->sets, "NAME=VALUE model parameter override; repeatable");
  c->add_option("--min-success", a->min_success, "Exit 4 when any of the 16 cells is below this rate");
  c->add_option("--min-reward", a->min_reward, "Exit 4 when the mean reward is below this");
  c->callback([a, &exit_code] { exit_code = run_evaluate(*a); });
}

}  // namespace rdip::cli
