// controller: the exported policy or the LQR at 100 Hz on the bridge's State stream
// (controller.h). At exit the summary (commands, mode switches, with --plan the planning times)
// goes to stderr.
// Exit status (docs/services.md): 0 stopped by a signal or --duration; 2 bad input (one line,
// before anything starts); 3 a failure (DDS could not be set up).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <string>
#include <vector>

#include "core/command_line.h"
#include "core/format.h"
#include "core/service_main.h"
#include "model/params.h"
#include "controller.h"
#include "cli/catch_options.h"
#include "cli/security_options.h"

int main(int argc, char** argv) {
  using namespace rdip;
  using namespace rdip::controller;
  const auto bad_config = [](const std::string& what) { return service::bad_input("controller", what); };
  Config c;
  std::vector<std::string> sets;
  std::vector<double> q;
  // Each option's own bounds are checked as it is parsed (the error names the flag); those of one
  // option against another after the parse; Config::validate() stays behind them.
  CLI::App app{"RDIP controller: exported policy or LQR at 100 Hz", "controller"};
  app.add_option("--mode", c.mode, "lqr | policy")->check(CLI::IsMember({"lqr", "policy"}));
  app.add_option("--policy", c.policy, "exported policy (.rdpol)");
  app.add_flag("!--no-fallback", c.catching.fallback, "policy mode: never switch to the LQR");
  cli::add_catch_options(app, c.catching, "policy mode: ");
  app.add_option("--domain", c.domain, "DDS domain")->check(in_range(0, 232));
  app.add_option("--topic-prefix", c.topic_prefix, "DDS topic prefix");
  app.add_option("--rig", c.rig_name, "rig name (DDS key)");
  app.add_option("--period-ms", c.period_ms, "control period [ms]")->check(in_range(1, 100));
  app.add_option("--command-deadline-ms", c.command_deadline_ms, "offered DEADLINE of Command [ms]")
      ->check(above(0));
  app.add_option("--target", c.initial_target, "target EP until one arrives (-1: none)")->check(in_range(-1, 3));
  app.add_option("--duration", c.duration, "stop after this many seconds (0: until a signal)")
      ->check(finite_at_least(0));
  app.add_option("--lqr-q", q, "six state weights")->expected(6)->check(finite_at_least(0));  // each
  app.add_option("--lqr-r", c.lqr.r, "input weight")->check(above(0));
  app.add_option("--lqr-robust", c.lqr.robust_spread,
                 "design the LQR to hold plants with every parameter off by up to +-S (0: on the model alone)")
      ->check(CLI::Range(0.0, 0.5));
  std::string params_file;
  app.add_option("--params", params_file,
                 "the rig's model for the LQR design and the plans (YAML, libs/model format, e.g. rdip identify's; "
                 "default Table 2); a policy from rdip make-policy --params FILE is run with the same FILE");
  app.add_option("--set", sets, "NAME=VALUE: model parameter for the LQR design (and the plans' model)");
  app.add_flag("--plan", c.plan, "policy mode: refine each action by a fresh MPPI plan from the measured state");
  app.add_option("--plan-samples", c.planning.samples, "--plan: sampled input sequences per step")
      ->check(in_range(2, mpc::MppiOptions::kMaxSamples));
  app.add_option("--plan-horizon", c.planning.horizon, "--plan: agent steps planned ahead")
      ->check(in_range(1, mpc::MppiOptions::kMaxHorizon));
  app.add_option("--plan-sigma", c.planning.sigma, "--plan: noise std on the action (action units)")
      ->check(above(0));
  app.add_option("--plan-latency-ms", c.plan_latency_ms, "--plan: the delay the plans assume before their first input acts [ms]")
      ->check(finite_at_least(0));
  app.add_option("--slow-write-us", c.slow_write_us, "a Command write taking longer is counted slow (exit line) [us]")
      ->capture_default_str()
      ->check(in_range(0.0, 1e6));
  app.add_option("--plan-budget-ms", c.plan_budget_ms, "--plan: after a plan that took longer, one period acts unplanned [ms]")
      ->check(above(0));
  cli::SecurityOptions security;
  security.add_to(app, "controller");
  if (auto exit_status = rdip::parse_command_line(app, argc, argv, "controller")) return *exit_status;
  if (auto p = security.problem(false); !p.empty()) return bad_config(p);
  if (auto st = security.check(); !st) return bad_config(st.message());
  c.security = security.files();
  for (const char* name : {"--plan-samples", "--plan-horizon", "--plan-sigma", "--plan-latency-ms", "--plan-budget-ms"})
    if (!c.plan && app.get_option(name)->count() > 0) return bad_config(std::string(name) + " takes effect only with --plan");
  if (c.mode != "policy" && app.get_option("--no-fallback")->count() > 0)
    return bad_config("--no-fallback takes effect only with --mode policy");
  if (!(c.command_deadline_ms >= c.period_ms))
    return bad_config("--command-deadline-ms (" + format_number(c.command_deadline_ms) + ") must be >= --period-ms (" +
                      format_number(c.period_ms) + ")");
  // A plan's assumed latency lies within one control period.
  if (!(c.plan_latency_ms < c.period_ms))
    return bad_config("--plan-latency-ms (" + format_number(c.plan_latency_ms) + ") must be < --period-ms (" +
                      format_number(c.period_ms) + ")");
  if (!q.empty())
    for (int i = 0; i < 6; ++i) c.lqr.q[i] = q[i];
  c.lqr.dt = c.period_ms * 1e-3;
  auto set = model::params_from_options(params_file, sets);
  if (!set) return bad_config(set.message());
  c.params = *set;
  if (auto p = c.validate(); !p.empty()) return bad_config(join_problems(p));
  auto steering = make_steering(c);
  if (!steering) return bad_config(steering.message());
  return service::create_run_report<Controller>(
      "controller", [&] { return Controller::create(c, std::move(*steering)); },
      [&c](const Summary& s) {
        std::fprintf(stderr,
                     "controller: %llu commands, %llu mode switches; Command writes: %llu failed, %llu over %.0f us, "
                     "longest %.1f us\n",
                     static_cast<unsigned long long>(s.commands), static_cast<unsigned long long>(s.switches),
                     static_cast<unsigned long long>(s.command_write_failed),
                     static_cast<unsigned long long>(s.command_write_slow), c.slow_write_us, s.command_write_max_us);
        if (s.planned)
          std::fprintf(stderr,
                       "controller: %llu planned commands, planning %.2f ms mean, %.2f ms max; %llu unplanned after a "
                       "plan over the %.1f ms budget\n",
                       static_cast<unsigned long long>(s.plans), s.plan_ms_mean, s.plan_ms_max,
                       static_cast<unsigned long long>(s.unplanned), c.plan_budget_ms);
        return service::kDone;
      });
}
