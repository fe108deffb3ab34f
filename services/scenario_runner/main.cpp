// scenario_runner: plays a scenario (scenarios/*.yaml) against a hardware bridge (in front of
// the virtual rig or the real one) over Cyclone DDS, records the State stream, evaluates the
// checks and writes a report: report.json, run.csv and plot.png (theta, alpha, beta, u over time,
// like the paper's Figs. 8-9; needs gnuplot) into --out.
// Exit codes: 0 every check passed, 1 a check failed, 2 bad configuration or scenario file,
// 3 the run could not be made (no State from the bridge, the bridge never became ACTIVE), 4 the
// report could not be written (each file appears whole or not at all; a run's files replace the
// last run's, none of which stays beside them).
#include <CLI/CLI.hpp>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <thread>

#include "core/binary_io.h"
#include "core/command_line.h"
#include "core/json_write.h"
#include "control/rt_loop.h"
#include "cyclone/rt_topics.h"
#include "services/scenario_runner/scenario.h"
#include "shared/security_options.h"

namespace rdip::scenario {
namespace {

constexpr int kWriteFailed = 4;

using namespace std::chrono_literals;

struct Config {
  std::string scenario;
  std::string out = "out/scenario";
  int domain = 60;
  std::string topic_prefix = "rdip/rt";
  std::string rig_name = "rig0";
  bool virtual_rig = true;  // send the initial state as a set-state disturbance
  bool activate = true;     // ACTIVATE the bridge before the run, DEACTIVATE after
  double wait = 10.0;       // seconds to wait for the bridge's State
  double settle = 0.3;      // after placing the rig: hold + release time before t = 0 [s]
  bool plot = true;
  std::optional<security::SecurityFiles> security;  // DDS-Security (docs/security.md); none: without

  std::vector<std::string> validate() const {
    std::vector<std::string> p;
    if (scenario.empty()) p.push_back("give a scenario file (--scenario)");
    if (domain < 0 || domain > 232) p.push_back("domain must be 0..232");
    if (!(wait > 0)) p.push_back("wait must be > 0 s");
    if (!(settle >= 0)) p.push_back("settle must be >= 0 s");
    return p;
  }
};

class Runner {
 public:
  Runner(const Config& c, Scenario s) : c_(c), s_(std::move(s)) {}

  Status init() {
    auto p = cyclone::Participant::create(c_.domain, c_.security);
    if (!p) return p.status();
    dp_.emplace(std::move(*p));
    const cyclone::RtTopicNames n{c_.topic_prefix};
    for (auto [slot, desc, name] : {std::tuple{&ts_, &rdip_rt_State_desc, n.state()},
                                    std::tuple{&tt_, &rdip_rt_Target_desc, n.target()},
                                    std::tuple{&td_, &rdip_rt_Disturbance_desc, n.disturbance()},
                                    std::tuple{&tl_, &rdip_rt_LifecycleRequest_desc, n.lifecycle()},
                                    std::tuple{&te_, &rdip_rt_EStop_desc, n.estop()},
                                    std::tuple{&tr_, &rdip_rt_EStop_desc, n.estop_release()}}) {
      auto t = cyclone::Topic::create(*dp_, desc, name);
      if (!t) return t.status();
      slot->emplace(std::move(*t));
    }
    // Deep history: the runner records every State it can (best effort, 1 kHz).
    auto rs = cyclone::Reader<rdip_rt_State>::create(
        *dp_, *ts_, {cyclone::QosSpec::Reliability::kBestEffort, cyclone::QosSpec::Durability::kVolatile, 256, 50ms});
    if (!rs) return rs.status();
    state_.emplace(std::move(*rs));
    auto wt = cyclone::Writer<rdip_rt_Target>::create(*dp_, *tt_, cyclone::qos::latched());
    auto wd = cyclone::Writer<rdip_rt_Disturbance>::create(*dp_, *td_, cyclone::qos::event());
    auto wl = cyclone::Writer<rdip_rt_LifecycleRequest>::create(*dp_, *tl_, cyclone::qos::event());
    auto we = cyclone::Writer<rdip_rt_EStop>::create(*dp_, *te_, cyclone::qos::latched());
    auto wr = cyclone::Writer<rdip_rt_EStop>::create(*dp_, *tr_, cyclone::qos::event());
    if (!wt) return wt.status();
    if (!wr) return wr.status();
    if (!wd) return wd.status();
    if (!wl) return wl.status();
    if (!we) return we.status();
    target_.emplace(std::move(*wt));
    disturbance_.emplace(std::move(*wd));
    lifecycle_.emplace(std::move(*wl));
    estop_.emplace(std::move(*we));
    release_.emplace(std::move(*wr));
    return Status::Ok();
  }

  // 0 pass, 1 check failed, 3 run failed.
  int run(std::atomic<bool>& stop) {
    rdip_rt_State st{};
    if (!wait_for([&] { return state_->take_latest(st) > 0; }, c_.wait, stop)) {
      std::fprintf(stderr, "scenario_runner: no State on '%s/state' within %.1f s (is the bridge running?)\n",
                   c_.topic_prefix.c_str(), c_.wait);
      return 3;
    }
    // Subscribers of the events must be matched before anything is sent.
    wait_for([&] { return lifecycle_->matched_readers() > 0; }, 2.0, stop);
    wait_for([&] { return !c_.virtual_rig || disturbance_->matched_readers() > 0; }, 2.0, stop);
    wait_for([&] { return release_->matched_readers() > 0; }, 2.0, stop);
    std::optional<int> first_target;
    for (const auto& e : s_.events)
      if (e.target && e.at <= 0.0) first_target = e.target;
    if (first_target) send_target(*first_target);
    release_estop();
    if (c_.activate) {
      send_lifecycle(rdip_rt_TRANSITION_ACTIVATE);
      if (!wait_for([&] { state_->take_latest(st); return st.lifecycle == rdip_rt_LIFECYCLE_ACTIVE; }, 3.0, stop)) {
        std::fprintf(stderr, "scenario_runner: the bridge did not become ACTIVE (lifecycle %d)\n", st.lifecycle);
        return 3;
      }
    }
    if (s_.initial_state && c_.virtual_rig) {
      send_disturbance(rdip_rt_DISTURBANCE_SET_STATE, *s_.initial_state);
      std::this_thread::sleep_for(std::chrono::duration<double>(c_.settle));
    }
    state_->take_latest(st);  // drop what came before t = 0

    const std::int64_t t0 = control::monotonic_ns();
    std::size_t next_event = 0;
    while (!stop.load()) {
      const double t = 1e-9 * static_cast<double>(control::monotonic_ns() - t0);
      if (t > s_.duration) break;
      for (; next_event < s_.events.size() && s_.events[next_event].at <= t; ++next_event) fire(s_.events[next_event]);
      while (state_->take_one(st)) {
        if (c_.rig_name != st.rig) continue;
        run_.push_back({1e-9 * static_cast<double>(control::monotonic_ns() - t0),
                        {st.theta, st.alpha, st.beta, st.dtheta, st.dalpha, st.dbeta}, st.u,
                        static_cast<int>(st.lifecycle), st.flags});
      }
      std::this_thread::sleep_for(2ms);
    }
    if (c_.activate) send_lifecycle(rdip_rt_TRANSITION_DEACTIVATE);
    return report();
  }

 private:
  template <class F>
  bool wait_for(F f, double seconds, std::atomic<bool>& stop) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end && !stop.load()) {
      if (f()) return true;
      std::this_thread::sleep_for(5ms);
    }
    return false;
  }
  void send_target(int ep) {
    rdip_rt_Target t{};
    cyclone::set_string(t.rig, c_.rig_name);
    t.seq = ++seq_;
    t.ep = ep;
    target_->write(t);
  }
  void send_lifecycle(rdip_rt_LifecycleTransition tr) {
    rdip_rt_LifecycleRequest r{};
    cyclone::set_string(r.rig, c_.rig_name);
    r.seq = ++seq_;
    r.transition = tr;
    lifecycle_->write(r);
  }
  // A release goes on the operators' topic; the press topic gets engaged = false too, so that
  // this writer's latched press does not latch a bridge that starts later.
  void release_estop() {
    rdip_rt_EStop e{};
    cyclone::set_string(e.rig, c_.rig_name);
    e.engaged = false;
    release_->write(e);
    estop_->write(e);
  }
  void send_disturbance(rdip_rt_DisturbanceKind kind, const model::State& x) {
    rdip_rt_Disturbance d{};
    cyclone::set_string(d.rig, c_.rig_name);
    d.seq = ++seq_;
    d.kind = kind;
    d.theta = x.theta, d.alpha = x.alpha, d.beta = x.beta;
    d.dtheta = x.dtheta, d.dalpha = x.dalpha, d.dbeta = x.dbeta;
    disturbance_->write(d);
  }
  void fire(const Event& e) {
    if (e.target) send_target(*e.target);
    if (e.impulse_dalpha || e.impulse_dbeta)
      send_disturbance(rdip_rt_DISTURBANCE_IMPULSE, {0, 0, 0, 0, e.impulse_dalpha.value_or(0), e.impulse_dbeta.value_or(0)});
    if (e.estop) {
      rdip_rt_EStop m{};
      cyclone::set_string(m.rig, c_.rig_name);
      m.engaged = *e.estop;
      cyclone::set_string(m.reason, "scenario " + s_.name);
      if (m.engaged)
        estop_->write(m);
      else
        release_estop();
    }
  }

  // Writes `text` to `path` whole (a temporary renamed over it); false, said on stderr, if not.
  static bool write_whole(const std::string& path, const std::string& text) {
    if (Status st = write_text_atomically(path, text); !st) {
      std::fprintf(stderr, "scenario_runner: %s\n", st.message().c_str());
      return false;
    }
    return true;
  }

  int report() {
    const std::string dir = c_.out + "/";
    for (const char* name : {"run.csv", "report.json", "plot.png"}) std::remove((dir + name).c_str());  // one run's
    {
      std::ostringstream csv;
      csv << "t,theta,alpha,beta,dtheta,dalpha,dbeta,u,lifecycle,flags\n";
      char line[256];
      for (const auto& s : run_) {
        std::snprintf(line, sizeof line, "%.4f,%.6f,%.6f,%.6f,%.5f,%.5f,%.5f,%.4f,%d,%u\n", s.t, s.x.theta,
                      s.x.alpha, s.x.beta, s.x.dtheta, s.x.dalpha, s.x.dbeta, s.u, s.lifecycle, s.flags);
        csv << line;
      }
      if (!write_whole(dir + "run.csv", csv.str())) return kWriteFailed;
    }
    bool all = true;
    std::vector<CheckResult> results;
    for (const auto& c : s_.checks) {
      results.push_back(evaluate(c, run_));
      all = all && results.back().passed;
    }
    // Implicit check: the bridge never left ACTIVE for FAULT (a speed trip or a lost link), nor for
    // ESTOP unless the scenario engages one.
    bool estop_planned = false;
    for (const auto& e : s_.events) estop_planned = estop_planned || e.estop.value_or(false);
    std::optional<double> faulted;
    for (const auto& s : run_)
      if (!faulted && (s.lifecycle == rdip_rt_LIFECYCLE_FAULT || (!estop_planned && s.lifecycle == rdip_rt_LIFECYCLE_ESTOP)))
        faulted = s.t;
    {
      CheckResult r{"bridge stays ACTIVE", !faulted.has_value(), "no FAULT or unplanned ESTOP"};
      if (faulted) r.detail = "the bridge left ACTIVE (FAULT or ESTOP) at " + std::to_string(*faulted) + " s";
      if (run_.empty()) r = {"bridge stays ACTIVE", false, "no State recorded"};
      all = all && r.passed;
      results.push_back(r);
    }
    {
      Json js;
      js["scenario"] = s_.name;
      js["duration"] = significant(s_.duration);  // 6 significant digits, as it always had
      js["samples"] = run_.size();
      js["passed"] = all;
      js["checks"] = Json::array();
      for (const auto& r : results) js["checks"].push_back({{"name", r.name}, {"passed", r.passed}, {"detail", r.detail}});
      if (!write_whole(dir + "report.json", json_text(js) + "\n")) return kWriteFailed;
    }
    if (c_.plot) plot(dir);
    for (const auto& r : results)
      std::printf("%s  %s: %s\n", r.passed ? "PASS" : "FAIL", r.name.c_str(), r.detail.c_str());
    std::printf("%s: %s (%zu samples, report in %s)\n", s_.name.c_str(), all ? "passed" : "FAILED", run_.size(),
                c_.out.c_str());
    return all ? 0 : 1;
  }

  void plot(const std::string& dir) {
    const std::string script = dir + "plot.gp";
    {
      std::ofstream gp(script);
      gp << "set terminal pngcairo size 1000,900 noenhanced\nset output '" << dir << "plot.png'\nset datafile separator ','\n"
         // Angles wrapped to [-pi/2, 3pi/2): up is 0 and down is pi, so neither equilibrium
         // sits on the cut (plain wrapping to [-pi, pi] draws every hanging pendulum as a
         // square wave between -pi and pi).
         << "w(x) = atan2(sin(x - pi/2), cos(x - pi/2)) + pi/2\n"
         << "set multiplot layout 4,1 title '" << s_.name << "'\nset grid\nunset key\n"
         << "set ylabel 'theta [rad]'\nplot '" << dir << "run.csv' every ::1 using 1:2 with lines lw 1.5\n"
         << "set ylabel 'alpha [rad] (0 up, pi down)'\nset yrange [-pi/2:3*pi/2]\nset ytics ('-pi/2' -pi/2, '0' 0, 'pi/2' pi/2, 'pi' pi, '3pi/2' 3*pi/2)\nplot '" << dir << "run.csv' every ::1 using 1:(w($3)) with lines lw 1.5\n"
         << "set ylabel 'beta [rad] (0 in line)'\nplot '" << dir << "run.csv' every ::1 using 1:(w($4)) with lines lw 1.5\n"
         << "set autoscale y\nset ytics auto\nset ylabel 'u [rad/s^2]'\nset xlabel 't [s]'\nplot '" << dir << "run.csv' every ::1 using 1:8 with lines lw 1.5\n"
         << "unset multiplot\n";
    }
    const std::string cmd = "gnuplot '" + script + "' 2>/dev/null";
    if (std::system(cmd.c_str()) != 0) std::fprintf(stderr, "scenario_runner: warning: gnuplot failed; no plot.png\n");
  }

  Config c_;
  Scenario s_;
  std::vector<Sample> run_;
  unsigned long long seq_ = 0;
  std::optional<cyclone::Participant> dp_;
  std::optional<cyclone::Topic> ts_, tt_, td_, tl_, te_, tr_;
  std::optional<cyclone::Reader<rdip_rt_State>> state_;
  std::optional<cyclone::Writer<rdip_rt_Target>> target_;
  std::optional<cyclone::Writer<rdip_rt_Disturbance>> disturbance_;
  std::optional<cyclone::Writer<rdip_rt_LifecycleRequest>> lifecycle_;
  std::optional<cyclone::Writer<rdip_rt_EStop>> estop_, release_;
};

}  // namespace
}  // namespace rdip::scenario

int main(int argc, char** argv) {
  using namespace rdip;
  using namespace rdip::scenario;
  Config c;
  CLI::App app{"Plays a scenario against a hardware bridge and checks the result", "scenario_runner"};
  app.add_option("scenario,--scenario", c.scenario, "scenario file (YAML)");
  app.add_option("--out", c.out, "report folder");
  app.add_option("--domain", c.domain, "DDS domain")->check(in_range(0, 232));
  app.add_option("--topic-prefix", c.topic_prefix, "DDS topic prefix");
  app.add_option("--rig", c.rig_name, "rig name (DDS key)");
  app.add_flag("!--real-rig", c.virtual_rig, "a real rig: no set-state disturbance");
  app.add_flag("!--no-activate", c.activate, "do not ACTIVATE/DEACTIVATE the bridge");
  app.add_option("--wait", c.wait, "seconds to wait for the bridge")->check(positive());
  app.add_flag("!--no-plot", c.plot, "skip plot.png");
  cli::SecurityOptions security;
  security.add_to(app, "runner");
  if (auto exit_status = rdip::parse_command_line(app, argc, argv, "scenario_runner")) return *exit_status;
  if (auto p = security.problem(false); !p.empty()) {
    std::fprintf(stderr, "scenario_runner: %s\n", p.c_str());
    return 2;
  }
  if (auto st = security.check(); !st) {
    std::fprintf(stderr, "scenario_runner: %s\n", st.message().c_str());
    return 2;
  }
  c.security = security.files();
  if (auto p = c.validate(); !p.empty()) {
    std::fprintf(stderr, "scenario_runner: %s\n", join_problems(p).c_str());
    return 2;
  }
  auto s = load_scenario(c.scenario);
  if (!s) {
    std::fprintf(stderr, "scenario_runner: %s\n", s.message().c_str());
    return 2;
  }
  // The report folder, made and checked before the rig moves (a run cannot be played again).
  std::error_code ec;
  std::filesystem::create_directories(c.out, ec);
  const Status writable = ec || !std::filesystem::is_directory(c.out) ? Status(Error{ec ? ec.message() : "not a folder"})
                                                                       : can_write_beside(c.out + "/report.json");
  if (!writable) {
    std::fprintf(stderr, "scenario_runner: --out '%s' is not a folder that can be made or written: %s\n", c.out.c_str(),
                 writable.message().c_str());
    return 2;
  }
  std::atomic<bool> stop{false};
  control::install_stop_signals(&stop);
  Runner runner(c, std::move(*s));
  if (auto st = runner.init(); !st) {
    std::fprintf(stderr, "scenario_runner: %s\n", st.message().c_str());
    return 3;
  }
  return runner.run(stop);
}
