#include "make_policy_view.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "core/binary_io.h"
#include "gnuplot.h"

namespace rdip::cli {

namespace {

// "1h05m", "12m", "40s"; "?" when unknown.
std::string duration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  char buf[32];
  const long t = std::lround(s);
  if (t >= 3600)
    std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, (t % 3600) / 60);
  else if (t >= 60)
    std::snprintf(buf, sizeof buf, "%ldm", t / 60);
  else
    std::snprintf(buf, sizeof buf, "%lds", t);
  return buf;
}

std::string bar(double fraction, int width = 20) {
  const auto full = static_cast<std::size_t>(std::lround(std::clamp(fraction, 0.0, 1.0) * width));
  std::string out(1, '[');
  out.append(full, '#');
  out.append(static_cast<std::size_t>(width) - full, '-');
  out += ']';
  return out;
}

std::string candidate_text(const recipe::Candidate& c) {
  return c.stage + " " + std::to_string(c.id) + ": " + c.score.line();
}

}  // namespace

View::View(const recipe::RecipeOptions& o, std::string who) : o_(o), who_(std::move(who)), tty_(isatty(1) != 0) {}

void View::log(const std::string& line) {
  finish();
  char stamp[32];
  std::snprintf(stamp, sizeof stamp, "[%8s] ", duration(last_elapsed_).c_str());
  std::printf("%s%s\n", stamp, line.c_str());
  std::fflush(stdout);
  // Into the run's log once the run has claimed --out (a line before that waits: an empty
  // directory given is not to be written into before it is the run's).
  pending_ += stamp + line + "\n";
  std::error_code ec;
  if (std::filesystem::exists(o_.out_dir + "/recipe.state", ec)) {
    std::ofstream(o_.out_dir + "/make_policy.log", std::ios::app) << pending_;
    pending_.clear();
  }
}

void View::progress(const recipe::Progress& p) {
  last_elapsed_ = p.elapsed_s;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_draw_ < std::chrono::seconds(1) && !p.latest) return;
  last_draw_ = now;
  char head[96];
  std::snprintf(head, sizeof head, "%s %d/%d", recipe::stage_name(p.stage), static_cast<int>(p.stage) + 1, recipe::kStages);
  std::string line = std::string(head) + " " + bar(p.fraction) + " " + std::to_string(static_cast<int>(std::lround(100 * p.fraction))) +
                     "% " + p.units + ", ETA " + duration(p.eta_s) + " | " + duration(p.elapsed_s) + " of " + duration(p.budget_s);
  std::string status = line + "\n";
  if (!p.detail.empty()) status += "  " + p.detail + "\n";
  if (p.latest) status += "  latest candidate " + candidate_text(*p.latest) + "\n";
  if (p.best) {
    line += " | best " + candidate_text(*p.best);
    status += "  best candidate " + candidate_text(*p.best) + (p.best->score.meets(o_.bar) ? " (meets the bar)" : "") + "\n";
  }
  if (std::error_code ec; std::filesystem::exists(o_.out_dir + "/recipe.state", ec))
    (void)write_text_atomically(o_.out_dir + "/status.txt", status);
  if (tty_) {
    std::printf("\r\033[K%s", line.c_str());
    drawn_ = true;
  } else if (now - last_print_ >= std::chrono::seconds(30)) {
    last_print_ = now;
    std::printf("%s\n", line.c_str());
  }
  std::fflush(stdout);
}

void View::done(const std::string& verdict, const recipe::Candidate& best, const recipe::Score& report) {
  (void)write_text_atomically(o_.out_dir + "/status.txt", verdict + " after " + duration(last_elapsed_) + "\n  policy.rdpol = " +
                                                            best.file + "\n  report (seed 0): " + report.line() + "\n");
}

void View::finish() {
  if (drawn_) std::printf("\n");
  drawn_ = false;
}

void View::plot_curve() {
  namespace fs = std::filesystem;
  const fs::path dir(o_.out_dir);
  const fs::path script = dir / "curve.gp";
  std::ofstream gp(script);
  gp << "set terminal pngcairo size 900,700 noenhanced\n"
     << "set output '" << (dir / "curve.png").string() << "'\n"
     << "set datafile separator ','\nset key bottom right\nset multiplot layout 2,1\n"
     << "set title 'rdip make-policy: candidates (scored on the rig parameters, selection seed)'\n"
     << "set xlabel 'run time [h]'\nset ylabel 'mean reward'\n"
     << "plot '" << (dir / "candidates.csv").string() << "' every ::1 using ($4/3600):6 with linespoints title 'alone', "
     << "'' every ::1 using ($4/3600):8 with linespoints title 'deployed', " << o_.bar.alone_reward
     << " with lines dashtype 2 title 'bar (alone)'\n"
     << "set title ''\nset ylabel 'worst cell'\nset yrange [0:1.05]\n"
     << "plot '' every ::1 using ($4/3600):5 with linespoints title 'alone', "
     << "'' every ::1 using ($4/3600):7 with linespoints title 'deployed', "
     << "'' every ::1 using ($4/3600):9 with linespoints title 'deployed, parameters +-10 %'\n"
     << "unset multiplot\n";
  gp.close();
  run_gnuplot(script.string(), who_, (dir / "curve.png").string());
}

}  // namespace rdip::cli
