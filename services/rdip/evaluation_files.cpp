#include "evaluation_files.h"

#include <filesystem>
#include <fstream>
#include <utility>

#include "core/binary_io.h"
#include "gnuplot.h"

namespace rdip::cli {

namespace {

// "# from to success_rate" rows: the start EP, the target EP, the rate (the heat map plots
// x = target, y = start). Before session 22 the rows held "to from" under this same header.
std::string matrix_csv(const eval::EvalReport& r) {
  std::string csv = "# from to success_rate\n";
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) csv += std::to_string(i) + " " + std::to_string(j) + " " + std::to_string(r.matrix[i][j].rate()) + "\n";
  return csv;
}

// A heat map `stem`.png, drawn by gnuplot from `csv` (in dir). A missing gnuplot is a warning,
// not an error.
void plot_heatmap(const std::filesystem::path& dir, const std::string& csv, const std::string& stem,
                  const std::string& title, const std::string& who) {
  const auto script = dir / (stem + ".gp");
  std::ofstream gp(script);
  gp << "set terminal pngcairo size 640,560 font ',11'\n"
     << "set output '" << (dir / (stem + ".png")).string() << "'\n"
     << "set title '" << title << "'\n"
     << "set xlabel 'target'\nset ylabel 'start'\n"
     << "set xtics ('EP0' 0, 'EP1' 1, 'EP2' 2, 'EP3' 3)\nset ytics ('EP0' 0, 'EP1' 1, 'EP2' 2, 'EP3' 3)\n"
     << "set yrange [3.5:-0.5]\nset xrange [-0.5:3.5]\nset cbrange [0:1]\n"
     << "set palette defined (0 '#b2182b', 0.5 '#f7f7f7', 1 '#2166ac')\n"
     << "plot '" << (dir / csv).string() << "' using 2:1:3 with image notitle, "
     << "'' using 2:1:(sprintf('%.2f', $3)) with labels notitle\n";
  gp.close();
  run_gnuplot(script.string(), who, (dir / (stem + ".png")).string());
}

}  // namespace

Status write_evaluation_files(const std::string& out_dir, const eval::EvalReport& report, const eval::EvalOptions& o,
                              const std::string& policy_path, const std::vector<eval::ConditionReport>& robust,
                              const std::string& who) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec) return Error{"cannot create " + out_dir + ": " + ec.message()};
  const fs::path dir(out_dir);
  // The per-condition files of an earlier run there go: the folder holds one run's report.
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string(), x = e.path().extension().string();
    if ((n.rfind("matrix_", 0) == 0 && x == ".csv") || (n.rfind("heatmap_", 0) == 0 && (x == ".png" || x == ".gp")))
      fs::remove(e.path(), ec);
  }
  std::vector<std::pair<std::string, std::string>> files{{"report.json", eval::to_json(report, o, policy_path, robust)},
                                                         {"matrix.csv", matrix_csv(report)}};
  for (const auto& c : robust) files.emplace_back("matrix_" + c.condition.name + ".csv", matrix_csv(c.report));
  for (const auto& [name, text] : files)
    if (auto s = write_text_atomically((dir / name).string(), text); !s) return s;
  plot_heatmap(dir, "matrix.csv", "heatmap", "Transition success rate (from row to column)", who);
  for (const auto& c : robust)
    plot_heatmap(dir, "matrix_" + c.condition.name + ".csv", "heatmap_" + c.condition.name,
                 "Transition success rate, " + c.condition.label, who);
  return Status::Ok();
}

}  // namespace rdip::cli
