// The scenario runner's report (scenario_runner.h, write_report): report.json, run.csv and
// plot.png, each written whole.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>

#include "core/binary_io.h"
#include "core/json_write.h"
#include "scenario_runner.h"

namespace rdip::scenario {
namespace {

void plot(const std::string& dir, const Scenario& s) {
    const std::string script = dir + "plot.gp";
    {
      std::ofstream gp(script);
      gp << "set terminal pngcairo size 1000,900 noenhanced\nset output '" << dir << "plot.png'\nset datafile separator ','\n"
         // Angles wrapped to [-pi/2, 3pi/2): up is 0 and down is pi, so neither equilibrium
         // sits on the cut (plain wrapping to [-pi, pi] draws every hanging pendulum as a
         // square wave between -pi and pi).
         << "w(x) = atan2(sin(x - pi/2), cos(x - pi/2)) + pi/2\n"
         << "set multiplot layout 4,1 title '" << s.name << "'\nset grid\nunset key\n"
         << "set ylabel 'theta [rad]'\nplot '" << dir << "run.csv' every ::1 using 1:2 with lines lw 1.5\n"
         << "set ylabel 'alpha [rad] (0 up, pi down)'\nset yrange [-pi/2:3*pi/2]\nset ytics ('-pi/2' -pi/2, '0' 0, 'pi/2' pi/2, 'pi' pi, '3pi/2' 3*pi/2)\nplot '" << dir << "run.csv' every ::1 using 1:(w($3)) with lines lw 1.5\n"
         << "set ylabel 'beta [rad] (0 in line)'\nplot '" << dir << "run.csv' every ::1 using 1:(w($4)) with lines lw 1.5\n"
         << "set autoscale y\nset ytics auto\nset ylabel 'u [rad/s^2]'\nset xlabel 't [s]'\nplot '" << dir << "run.csv' every ::1 using 1:8 with lines lw 1.5\n"
         << "unset multiplot\n";
    }
    const std::string cmd = "gnuplot '" + script + "' 2>/dev/null";
    if (std::system(cmd.c_str()) != 0) std::fprintf(stderr, "scenario_runner: warning: gnuplot failed; no plot.png\n");
  }

}  // namespace

Status write_report(const Config& config, const Scenario& scenario, const RunSummary& summary) {
  const std::string dir = config.out + "/";
  for (const char* name : {"run.csv", "report.json", "plot.png"}) std::remove((dir + name).c_str());  // one run's
  std::ostringstream csv;
  csv << "t,theta,alpha,beta,dtheta,dalpha,dbeta,u,lifecycle,flags\n";
  char line[256];
  for (const auto& s : summary.run) {
    std::snprintf(line, sizeof line, "%.4f,%.6f,%.6f,%.6f,%.5f,%.5f,%.5f,%.4f,%d,%u\n", s.t, s.x.theta, s.x.alpha,
                  s.x.beta, s.x.dtheta, s.x.dalpha, s.x.dbeta, s.u, s.lifecycle, s.flags);
    csv << line;
  }
  if (Status st = write_text_atomically(dir + "run.csv", csv.str()); !st) return st;
  Json js;
  js["scenario"] = scenario.name;
  js["duration"] = significant(scenario.duration);  // 6 significant digits, as it always had
  js["samples"] = summary.run.size();
  js["passed"] = summary.passed;
  js["checks"] = Json::array();
  for (const auto& r : summary.results) js["checks"].push_back({{"name", r.name}, {"passed", r.passed}, {"detail", r.detail}});
  if (Status st = write_text_atomically(dir + "report.json", json_text(js) + "\n"); !st) return st;
  if (config.plot) plot(dir, scenario);
  return Status::Ok();
}

}  // namespace rdip::scenario
