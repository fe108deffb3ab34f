#include "demos_command.h"

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "cli/cli.h"
#include "core/binary_io.h"
#include "cli/deployed_path.h"
#include "cli/output_file.h"
#include "core/stop_signal.h"
#include "mpc/teacher.h"
#include "cli/catch_options.h"
#include "cli/option_pairs.h"

namespace rdip::cli {

namespace {

constexpr const char* kWho = "rdip-lab demos";

struct DemosArgs {
  std::string policy, out;
  bool append = false;
  mpc::TeacherOptions teacher;
  double save_every = 60;
  std::optional<std::uint64_t> planner_seed;
  std::string teacher_kind = "planner", student;
  DeployedPathArgs path;  // the deployed sensing path in the episodes (and the planner's rollouts)
};

// What SIGINT/SIGTERM stop (StopOnSignal wants a stop()).
std::string describe(const DemosArgs& a) {
  const mpc::MppiOptions& m = a.teacher.mppi;
  const env::EnvOptions& e = a.teacher.env;
  char buf[256];
  std::string d = "rdip-lab demos " + a.policy;
  if (a.teacher.kind == mpc::TeacherKind::kDeployed) {
    d += a.teacher.lqr_catch ? " --teacher deployed: the policy with the LQR catch labels"
                             : " --teacher deployed: the policy alone labels";
    d += a.student.empty() ? " and acts" : ", the student " + a.student + " acts";
  } else {
    std::snprintf(buf, sizeof buf, ": MPPI %d samples, horizon %d, sigma %g, temperature %g, %d iteration(s), seed %llu; ",
                  m.samples, m.horizon, m.sigma, m.temperature, m.iterations, static_cast<unsigned long long>(m.seed));
    d += buf;
    d += a.teacher.lqr_catch ? "with the LQR catch" : "policy alone";
    if (a.teacher.label_only) d += "; labels only (the deployed controller acts)";
    if (a.teacher.fresh_plans) d += "; fresh plans";
  }
  std::snprintf(buf, sizeof buf,
                "; episodes of %d steps, %g at equilibrium, %g at target (angles %g rad, rates %g rad/s), parameter "
                "spread %g, seed %llu",
                e.episode_steps, e.start.at_equilibrium, e.start.at_target, e.start.target_angle, e.start.target_rate,
                e.param_spread, static_cast<unsigned long long>(e.seed));
  d += buf;
  if (e.encoders.on() || e.latency_steps > 0) {
    std::snprintf(buf, sizeof buf, "; deployed path: encoders %d/%d/%d counts, latency %d physics step(s)",
                  e.encoders.counts_theta, e.encoders.counts_alpha, e.encoders.counts_beta, e.latency_steps);
    d += buf;
    if (e.encoders.on()) d += std::string(", rates by the ") + env::rate_estimate_name(e.encoders.rates);
  }
  return d;
}

int run_demos(DemosArgs a) {
  if (auto st = apply_deployed_path(a.path, a.teacher.env); !st) return report_error(kWho, st.message()), kBadInput;
  auto policy = policy::Policy::load(a.policy);
  if (!policy) {
    report_error(kWho, policy.message());
    return kBadInput;
  }
  std::optional<policy::Policy> student;
  if (!a.student.empty()) {
    auto s = policy::Policy::load(a.student);
    if (!s) return report_error(kWho, s.message()), kBadInput;
    student.emplace(std::move(*s));
  }
  a.teacher.kind = a.teacher_kind == "deployed" ? mpc::TeacherKind::kDeployed : mpc::TeacherKind::kPlanner;
  trainer::Demos demos;
  if (Status s = can_write_beside(a.out); !s) return report_error(kWho, s.message()), kOutputFailed;
  if (std::filesystem::exists(a.out)) {
    if (!a.append) {
      report_error(kWho, "'" + a.out + "' exists: give --append to add to it, or another --out");
      return kBadInput;
    }
    auto d = trainer::load_demos(a.out);
    if (!d) {
      report_error(kWho, d.message());
      return kBadInput;
    }
    demos = std::move(*d);
    // Other starts than the file's earlier episodes.
    a.teacher.env.seed += static_cast<std::uint64_t>(demos.size());
  }
  // Not the starts' generator (unless given: the same states labelled with other noise).
  a.teacher.mppi.seed = a.planner_seed ? *a.planner_seed : a.teacher.env.seed ^ 0x6d707069;
  demos.notes += (demos.notes.empty() ? "" : "\n") + describe(a);
  StopFlag stop;
  StopOnSignal<StopFlag>::install();
  StopOnSignal<StopFlag>::attach(&stop);
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  auto last_save = t0;
  // What the paired return of the progress lines is.
  const char* paired = a.teacher.kind == mpc::TeacherKind::kDeployed
                           ? (student ? "the deployed controller, same starts" : "the same episodes")
                           : (a.teacher.label_only ? "the same episodes" : "without the planner");
  auto on_episode = [&](const mpc::TeacherProgress& p) {
    const double now = std::chrono::duration<double>(clock::now() - t0).count();
    if (std::chrono::duration<double>(clock::now() - last_save).count() < a.save_every) return;
    last_save = clock::now();
    if (const Status s = trainer::save_demos(a.out, demos); !s) {  // reported; the run goes on
      report_error(kWho, "cannot save (will try again): " + s.message());
      return;
    }
    std::printf("[%7.0fs] %lld steps, %lld episodes, mean return %.1f (%s: %.1f); %zu transitions in %s\n", now,
                static_cast<long long>(p.steps), static_cast<long long>(p.episodes), p.mean_return, paired,
                p.prior_mean_return, demos.size(), a.out.c_str());
    std::fflush(stdout);
  };
  auto result = mpc::teach(*policy, a.teacher, demos, stop.flag, on_episode, student ? &*student : nullptr);
  StopOnSignal<StopFlag>::detach();
  if (!result) {
    report_error(kWho, result.message());
    return kBadInput;
  }
  if (const Status s = trainer::save_demos(a.out, demos); !s) {
    report_error(kWho, s.message());
    return kOutputFailed;
  }
  // Whose episodes the mean return is, and the paired run's, where there is one.
  const bool deployed = a.teacher.kind == mpc::TeacherKind::kDeployed;
  const char* whose = student ? "the student's " : deployed || a.teacher.label_only ? "the deployed controller's " : "";
  char pair[96] = "";
  if (student || !(deployed || a.teacher.label_only))
    std::snprintf(pair, sizeof pair, " (%s, same starts: %.1f)",
                  student ? "the deployed controller's" : "without the planner", result->prior_mean_return);
  std::printf("%s: %lld steps, %lld episodes, %smean return %.1f%s; %zu %stransitions in %s\n",
              stop.flag.load() ? "stopped" : "done", static_cast<long long>(result->steps),
              static_cast<long long>(result->episodes), whose, result->mean_return, pair, demos.size(),
              student || a.teacher.label_only ? "labelled " : "", a.out.c_str());
  return kOk;
}

}  // namespace

void add_demos_command(CLI::App& app, int& exit_code) {
  auto a = std::make_shared<DemosArgs>();
  CLI::App* c = app.add_subcommand(
      "demos", "Demonstrations for rdip train --demos, or labels for rdip-lab distill: a policy refined by MPPI");
  c->footer("SIGINT or SIGTERM saves what was made and stops. Exit status: 0 done or stopped; 2 bad input "
            "(one line on stderr); 1 the file could not be written.");
  mpc::TeacherOptions& t = a->teacher;
  mpc::MppiOptions& m = t.mppi;
  env::EnvOptions& e = t.env;
  c->add_option("policy", a->policy, "The prior: an exported policy (.rdpol)")->required();
  c->add_option("--out", a->out, "Demonstrations file to write")->required();
  c->add_flag("--append", a->append, "Add to --out when it exists (its encoding must be the policy's)");
  // The bounds are those of mpc::TeacherOptions, env::EnvOptions and mpc::MppiOptions::validate(),
  // checked here so that the message names the flag.
  c->add_option("--steps", t.steps, "Transitions to add")->capture_default_str()->check(finite_at_least(1));
  c->add_option("--teacher", a->teacher_kind,
                "Who labels: planner (the deployed controller refined by MPPI) or deployed (the policy with the LQR "
                "catch itself, no planning; without --lqr-catch the policy alone)")
      ->check(CLI::IsMember({"planner", "deployed"}))->capture_default_str();
  c->add_option("--student", a->student,
                "With --teacher deployed: this policy acts alone and the deployed controller labels its states");
  c->add_flag("--label-only", t.label_only,
              "DAgger: the deployed controller acts and the planner labels the states it visits (for rdip-lab distill)");
  c->add_option("--episode-steps", e.episode_steps, "Agent steps per episode (10 ms each)")
      ->capture_default_str()
      ->check(finite_at_least(1));
  c->add_option("--start-at-equilibrium", e.start.at_equilibrium,
                "Fraction of episodes that start at rest near a random equilibrium instead of Eq. (15)")
      ->capture_default_str()
      ->check(in_range(0, 1));
  c->add_option("--start-at-target", e.start.at_target, "Fraction of episodes that start near their own target")
      ->capture_default_str()
      ->check(in_range(0, 1));
  const std::vector<CLI::Option*> near_target = {
      c->add_option("--target-start-angle", e.start.target_angle, "With --start-at-target: angle range [rad]")
          ->capture_default_str()
          ->check(finite_at_least(0)),
      c->add_option("--target-start-rate", e.start.target_rate,
                    "With --start-at-target: rate range [rad/s] (the evaluator's recovery impulses are 4 and 6)")
          ->capture_default_str()
          ->check(finite_at_least(0))};
  c->add_option("--param-spread", e.param_spread,
                "Each parameter times U(1-S, 1+S) per episode (0.1: +-10 %); the planner and the LQR keep Table 2, "
                "and the paired run draws its own")
      ->capture_default_str()
      ->check(interval(0, 1, "[)"));
  c->add_option("--seed", e.seed, "Seed of the starts and of the planner's noise")
      ->capture_default_str()
      ->check(whole_number());
  add_deployed_path_options(*c, a->path);  // (the labels: the planner's, from the exact state)
  std::vector<CLI::Option*> planning_flags = {
      c->add_flag("--fresh-plans", t.fresh_plans,
                  "Plan from the prior alone at every step (no warm start): labels that depend on the state only"),
      c->add_option("--planner-seed", a->planner_seed,
                    "Seed of the planner's noise (default: from --seed); with --label-only, the same states labelled "
                    "anew")
          ->check(whole_number())};
  std::vector<CLI::Option*> planning = {
      c->add_option("--samples", m.samples, "MPPI: sampled input sequences per step")
          ->capture_default_str()
          ->check(in_range(2, mpc::MppiOptions::kMaxSamples)),
      c->add_option("--horizon", m.horizon, "MPPI: agent steps planned ahead")
          ->capture_default_str()
          ->check(in_range(1, mpc::MppiOptions::kMaxHorizon)),
      c->add_option("--sigma", m.sigma, "MPPI: noise std on the policy's action (action units)")
          ->capture_default_str()
          ->check(above(0)),
      c->add_option("--temperature", m.temperature, "MPPI: softmax temperature in standard deviations of the scores")
          ->capture_default_str()
          ->check(above(0)),
      c->add_option("--iterations", m.iterations, "MPPI: plan refinements per step")
          ->capture_default_str()
          ->check(in_range(1, mpc::MppiOptions::kMaxIterations)),
      c->add_option("--knot-steps", m.knot_steps, "MPPI: agent steps between noise knots")
          ->capture_default_str()
          ->check(in_range(1, mpc::MppiOptions::kMaxHorizon))};
  c->add_flag("--lqr-catch", t.lqr_catch, "The deployed controller: the LQR catches near the target (as rdip train --lqr-catch)");
  std::vector<CLI::Option*> catching = add_catch_options(*c, t.catch_options, "With --lqr-catch: ");
  c->add_option("--save-every", a->save_every, "Seconds between saves of --out (0: after every episode)")
      ->capture_default_str()
      ->check(finite_at_least(0));
  planning.insert(planning.end(), planning_flags.begin(), planning_flags.end());
  c->callback([a, catching, planning, near_target, &exit_code] {
    const env::StartDistribution& start = a->teacher.env.start;
    if (const std::string p = start_shares_problem(start.at_equilibrium, start.at_target); !p.empty()) {
      report_error(kWho, p);
      exit_code = kBadInput;
      return;
    }
    for (const CLI::Option* o : near_target)
      if (a->teacher.env.start.at_target == 0 && o->count() > 0) {
        report_error(kWho, o->get_name() + " takes effect only with --start-at-target");
        exit_code = kBadInput;
        return;
      }
    if (!a->teacher.lqr_catch)
      for (const CLI::Option* o : catching)
        if (o->count() > 0) {
          report_error(kWho, o->get_name() + " takes effect only with --lqr-catch");
          exit_code = kBadInput;
          return;
        }
    if (!a->student.empty() && a->teacher_kind != "deployed") {
      report_error(kWho, "--student takes effect only with --teacher deployed");
      exit_code = kBadInput;
      return;
    }
    if (a->teacher_kind == "deployed" && a->teacher.label_only) {
      report_error(kWho, "--label-only is the planner's; with --teacher deployed give --student");
      exit_code = kBadInput;
      return;
    }
    if (a->teacher_kind == "deployed")
      for (const CLI::Option* o : planning)
        if (o->count() > 0) {
          report_error(kWho, o->get_name() + " is the planner's: --teacher deployed does not plan");
          exit_code = kBadInput;
          return;
        }
    exit_code = run_demos(*a);
  });
}

}  // namespace rdip::cli
