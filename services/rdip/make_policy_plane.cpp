#include "make_policy_plane.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <regex>
#include <set>

#include "cli/cli.h"
#include "core/binary_io.h"
#include "model/params.h"
#include "monitor.h"
#include "plane_launcher.h"

namespace rdip::cli {

namespace {

namespace fs = std::filesystem;
using clock = std::chrono::steady_clock;

PlaneLaunch launch_for(const trainer::TrainConfig& c, const PlaneTqcOptions& o) {
  PlaneLaunch l;
  l.workers = o.workers;
  l.bus = o.bus;
  l.run_dir = c.run_dir;
  l.steps = c.total_steps;
  l.envs = std::max(1, c.num_envs / o.workers);  // the stage's environments shared among the workers
  l.seed = c.tqc.seed;
  l.learning_starts = c.learning_starts;
  l.updates_per_step = c.updates_per_step;
  l.buffer = c.replay_capacity;
  l.tqc = c.tqc;
  l.env = env_args_of(c.env);  // the plant goes to the workers as a file (plant.yaml, below)
  l.lqr_catch = c.lqr_catch;
  l.catching = c.catch_options;
  l.catch_targets = c.catch_targets;
  l.checkpoint_every = c.checkpoint_every_s;
  l.candidate_every = c.candidate_every;
  l.update_threads = c.update_threads;  // the learner's, as the local stage's (the same bits on any count)
  return l;
}

// The candidates the learner has written, by their transition count.
std::map<std::int64_t, std::string> candidate_files(const std::string& run_dir) {
  static const std::regex name(R"(candidate-(\d{11})\.rdpol)");
  std::map<std::int64_t, std::string> found;
  std::error_code ec;
  for (fs::directory_iterator it(fs::path(run_dir) / "candidates", ec), end; !ec && it != end; it.increment(ec)) {
    std::smatch m;
    const std::string f = it->path().filename().string();
    if (std::regex_match(f, m, name)) found[std::stoll(m[1].str())] = it->path().string();
  }
  return found;
}

double field_of(const std::vector<Report>& reports, const std::string& kind, const std::string& name) {
  for (const Report& r : reports)
    if (r.kind == kind) return r.get(name);
  return 0;
}

}  // namespace

std::vector<std::string> plane_problems(const trainer::TrainConfig& c, int workers) {
  std::vector<std::string> p;
  const env::EnvOptions d;
  const tqc::TqcOptions t;
  auto no = [&](bool bad, const std::string& what) {
    if (bad) p.push_back(what + " cannot run on the training plane (--workers): its services do not take it");
  };
  no(c.env.dt != d.dt || c.env.substeps != d.substeps, "a physics step other than 1 ms x 10");
  no(c.env.u_max != d.u_max, "an action scale other than " + std::to_string(static_cast<int>(d.u_max)) + " rad/s^2");
  no(c.env.termination_reward != d.termination_reward, "a termination reward");
  no(c.env.limits.max_arm_angle != d.limits.max_arm_angle || c.env.limits.max_pendulum_speed != d.limits.max_pendulum_speed,
     "limits other than the arm speed's");
  no(c.env.encoders.on() || c.env.latency_steps != 0, "the encoders or a latency");
  bool field_spread = false;
  for (double s : c.env.field_spread) field_spread = field_spread || s > 0;
  no(field_spread, "a spread per parameter");
  no(c.env.seed != c.tqc.seed, "an environment seed other than the agent's");
  no(c.per.enabled, "prioritized replay from make-policy");
  no(!c.demos.empty() || !c.init_from.empty() || c.actor_freeze > 0, "demonstrations or a start agent");
  // The learner takes every TQC option of cli/tqc_options.h (--lr sets the critics' and alpha's).
  no(c.tqc.alpha_lr != c.tqc.critic_lr, "a learning rate of alpha other than the critics'");
  no(c.tqc.bc_weight != t.bc_weight, "behaviour cloning");
  if (c.total_steps <= c.learning_starts)
    p.push_back("with --workers the TQC stage's transitions (" + std::to_string(c.total_steps) +
                ") must be more than its learning starts (" + std::to_string(c.learning_starts) +
                "): the learner gets no batch before them");
  if (workers < 1 || workers > 256) p.push_back("--workers must be in [1, 256], got " + std::to_string(workers));
  return p;
}

recipe::TqcRunner plane_tqc_runner(const PlaneTqcOptions& o, std::function<void(const std::string&)> log) {
  return [o, log](const trainer::TrainConfig& c, bool resume, const std::function<void(const trainer::ProgressRow&)>& on_row,
                  const trainer::LocalTrainer::CandidateFn& on_candidate,
                  const std::atomic<bool>& halt) -> Result<trainer::TrainSummary> {
    if (auto p = plane_problems(c, o.workers); !p.empty()) return Error{join_problems(p)};
    PlaneLaunch l = launch_for(c, o);
    l.resume = resume;
    l.resume_command = "rdip make-policy --resume --out " + fs::path(c.run_dir).parent_path().string() + " (and the same options)";
    std::error_code ec;
    fs::create_directories(c.run_dir, ec);
    if (ec) return Error{"cannot create " + c.run_dir + ": " + ec.message()};
    // The workers read the plant and the catch's model from files (written whole, every start).
    l.env.params_path = c.run_dir + "/plant.yaml";
    l.catch_params_path = c.run_dir + "/catch_model.yaml";
    if (auto s = write_text_atomically(l.env.params_path, model::to_yaml(c.env.params)); !s) return Error{s.message()};
    if (auto s = write_text_atomically(l.catch_params_path, model::to_yaml(c.catch_options.lqr_model)); !s) return Error{s.message()};

    std::set<std::int64_t> handed;
    std::optional<Error> failed;
    bool enough = false;  // a candidate callback said stop
    double steps = 0, updates = 0, steps_mark = 0;
    auto mark = clock::now(), last_row = clock::now() - std::chrono::hours(1);
    const auto t0 = clock::now();
    // Hands over the candidates not yet handed, in order; false once one says stop or fails.
    auto hand_over = [&]() {
      for (const auto& [at, file] : candidate_files(c.run_dir)) {
        if (handed.count(at)) continue;
        handed.insert(at);
        auto p = policy::Policy::load(file);
        if (!p) return failed = Error{"the learner's candidate " + file + ": " + p.message()}, false;
        auto r = on_candidate(*p, at, static_cast<std::int64_t>(updates));
        if (!r) return failed = Error{r.message()}, false;
        if (*r) return enough = true, false;
      }
      return true;
    };
    PlaneHooks hooks;
    hooks.who = "rdip make-policy";
    hooks.say = log;
    hooks.handle_signals = false;
    hooks.on_poll = [&](const std::vector<Report>& reports) {
      steps = std::max(steps, field_of(reports, "buffer", "inserted"));
      updates = std::max(updates, field_of(reports, "learner", "updates"));
      const double dt = std::chrono::duration<double>(clock::now() - last_row).count();
      if (on_row && dt >= 5) {
        trainer::ProgressRow r;
        r.wall_s = std::chrono::duration<double>(clock::now() - t0).count();
        r.steps = static_cast<std::int64_t>(steps);
        r.updates = static_cast<std::int64_t>(updates);
        r.updates_per_s = field_of(reports, "learner", "updates_per_s");
        const double since = std::chrono::duration<double>(clock::now() - mark).count();
        r.steps_per_s = since > 0 ? (steps - steps_mark) / since : 0;
        double sum = 0;
        int n = 0;
        for (const Report& x : reports)
          if (const double m = x.get("mean_return", NAN); x.kind == "worker" && std::isfinite(m)) sum += m, ++n;
        r.mean_return = n > 0 ? sum / n : NAN;
        on_row(r);
        last_row = mark = clock::now(), steps_mark = steps;
      }
      return hand_over() && !halt.load();
    };
    const int rc = run_plane(l, [] { return true; }, hooks);
    if (failed) return *failed;
    if (rc != kOk) return Error{"the training plane ended with exit status " + std::to_string(rc) + " (see " + c.run_dir + "/logs)"};
    // The learner's last candidates (written as it reached its transitions).
    if (!enough && !halt.load()) hand_over();
    if (failed) return *failed;
    trainer::TrainSummary sum;
    sum.steps = static_cast<std::int64_t>(steps);
    sum.updates = static_cast<std::int64_t>(updates);
    sum.stopped_early = enough || halt.load();
    sum.wall_s = std::chrono::duration<double>(clock::now() - t0).count();
    return sum;
  };
}

}  // namespace rdip::cli
