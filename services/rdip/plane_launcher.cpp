#include "plane_launcher.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <thread>
#include <utility>

#include "bus/cli.h"
#include "cli/cli.h"
#include "core/format.h"
#include "monitor.h"
#include "plane_argv.h"
#include "trainer/local_trainer.h"

extern char** environ;

namespace rdip::cli {

namespace {

namespace fs = std::filesystem;
constexpr const char* kWho = "rdip train";
using clock = std::chrono::steady_clock;
double seconds_since(clock::time_point t) { return std::chrono::duration<double>(clock::now() - t).count(); }

std::atomic<bool> g_stop{false};
extern "C" void on_plane_signal(int) { g_stop.store(true); }

enum class Role { kBuffer, kLearner, kWorker };

struct Child {
  Child(Role r, std::string n, std::vector<std::string> a) : role(r), name(std::move(n)), argv(std::move(a)) {}
  Role role;
  std::string name;  // also the log file's stem (slashes become underscores)
  std::vector<std::string> argv;
  pid_t pid = -1;
  int restarts = 0;
  int quick_failures = 0;  // deaths in a row within 2 s of starting
  clock::time_point started;
  std::vector<clock::time_point> deaths;  // the learner's, within kCrashLoopWindowS
};

// A learner that dies this many times within this many seconds is in a crash loop: the run stops.
constexpr int kCrashLoopDeaths = 3;
constexpr double kCrashLoopWindowS = 120;
// The DDS-Security roles the plane joins as (libs/security/documents.cpp): the services', then
// the launcher's own reader of the metrics.
constexpr const char* kPlaneRoles[] = {"buffer", "learner", "worker", "monitor"};

// The last `n` lines of a log, each indented (for a message that ends a run).
std::string last_lines(const std::string& path, int n) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  std::string out;
  for (std::size_t i = lines.size() > static_cast<std::size_t>(n) ? lines.size() - n : 0; i < lines.size(); ++i)
    out += "    " + lines[i] + "\n";
  return out.empty() ? "    (the log is empty)\n" : out;
}

std::string join(const std::vector<int>& v) {
  std::string s;
  for (int x : v) {
    if (!s.empty()) s += ',';
    s += std::to_string(x);
  }
  return s;
}

// The service binaries: $RDIP_SERVICE_DIR, beside rdip (an installed layout), or in the build
// tree's services/NAME/NAME.
std::string service_binary(const std::string& name) {
  std::vector<fs::path> candidates;
  if (const char* d = std::getenv("RDIP_SERVICE_DIR"); d && *d) candidates.push_back(fs::path(d) / name);
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec).parent_path();
  candidates.push_back(self / name);
  candidates.push_back(self.parent_path() / name / name);
  for (const auto& c : candidates)
    if (fs::is_regular_file(c)) return c.string();
  return {};
}

pid_t spawn(const Child& c, const std::string& log) {
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
  posix_spawnattr_t attr;
  posix_spawnattr_init(&attr);
  // Own process group: a terminal's Ctrl-C reaches only the launcher, which stops the services
  // in order (workers, learner, buffer).
  posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attr, 0);
  std::vector<char*> args;
  for (const auto& a : c.argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  pid_t pid = -1;
  const int rc = posix_spawn(&pid, args[0], &fa, &attr, args.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  posix_spawnattr_destroy(&attr);
  return rc == 0 ? pid : -1;
}

std::string describe(int status) {
  if (WIFEXITED(status)) return "exited with status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return "was killed by signal " + std::to_string(WTERMSIG(status));
  return "stopped";
}

struct Plane {
  PlaneLaunch l;
  std::vector<Child> children;
  std::string logs;

  std::string log_of(const Child& c) const {
    std::string n = c.name;
    for (auto& ch : n)
      if (ch == '/') ch = '_';
    return (fs::path(logs) / (n + ".log")).string();
  }

  void write_pids() const {
    std::ofstream out(fs::path(l.run_dir) / "plane.pids.tmp");
    for (const auto& c : children) out << c.name << " " << c.pid << "\n";
    out.close();
    std::error_code ec;
    fs::rename(fs::path(l.run_dir) / "plane.pids.tmp", fs::path(l.run_dir) / "plane.pids", ec);
  }

  bool start(Child& c) {
    c.pid = spawn(c, log_of(c));
    c.started = clock::now();
    return c.pid > 0;
  }

  // Sends SIGTERM to every child of `role` and waits up to `limit_s`, then SIGKILL.
  void stop_role(Role role, double limit_s) {
    for (auto& c : children)
      if (c.role == role && c.pid > 0) ::kill(c.pid, SIGTERM);
    const auto t0 = clock::now();
    for (auto& c : children) {
      if (c.role != role || c.pid <= 0) continue;
      int status = 0;
      while (::waitpid(c.pid, &status, WNOHANG) == 0) {
        if (seconds_since(t0) > limit_s) {
          std::fprintf(stderr, "%s: %s did not stop within %.0f s: killed\n", kWho, c.name.c_str(), limit_s);
          ::kill(c.pid, SIGKILL);
          ::waitpid(c.pid, &status, 0);
          break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      c.pid = -1;
    }
  }

  // A dead learner is restarted from its last checkpoint (--resume; from the start when it had
  // none yet) while the buffer and the workers go on; the updates since that checkpoint are lost
  // (at most --checkpoint-every s of them). kCrashLoopDeaths within kCrashLoopWindowS stop the run
  // with what to do. False: the run must stop.
  bool restart_learner(Child& c, int status) {
    const auto now = clock::now();
    c.deaths.push_back(now);
    std::erase_if(c.deaths, [&](clock::time_point t) { return std::chrono::duration<double>(now - t).count() > kCrashLoopWindowS; });
    if (static_cast<int>(c.deaths.size()) >= kCrashLoopDeaths) {
      report_error(l.resume_command.empty() ? kWho : "rdip make-policy",
                   "the learner " + describe(status) + " (" + std::to_string(c.deaths.size()) + " deaths within " +
                       format_number(kCrashLoopWindowS) + " s): stopping the run. Its log is " + log_of(c) +
                       "; fix what it says, then continue with: " +
                       (l.resume_command.empty() ? "rdip train --resume --run-dir " + l.run_dir : l.resume_command));
      std::fprintf(stderr, "the learner's last lines:\n%s", last_lines(log_of(c), 10).c_str());
      return false;
    }
    const bool checkpoint = fs::exists(fs::path(l.run_dir) / "agent.ckpt");
    if (checkpoint && std::find(c.argv.begin(), c.argv.end(), "--resume") == c.argv.end()) c.argv.push_back("--resume");
    std::printf("learner %s: restarting it %s (restart %d)\n", describe(status).c_str(),
                checkpoint ? "from its last checkpoint" : "from the start (no checkpoint yet)", ++c.restarts);
    std::fflush(stdout);
    const bool started = start(c);
    write_pids();
    return started;
  }

  void stop_all() {
    stop_role(Role::kWorker, 15);
    stop_role(Role::kLearner, 120);
    stop_role(Role::kBuffer, 300);
  }
};

std::string progress_line(double wall, const std::vector<Report>& r, int workers) {
  double inserted = 0, size = 0, capacity = 0, updates = 0, ups = 0, version = 0, ret = 0, steps = 0;
  int rets = 0, seen_workers = 0;
  for (const auto& x : r) {
    if (x.kind == "buffer") inserted = x.get("inserted"), size = x.get("size"), capacity = x.get("capacity");
    if (x.kind == "learner") updates = x.get("updates"), ups = x.get("updates_per_s"), version = x.get("policy_version");
    if (x.kind == "worker") {
      ++seen_workers;
      steps += x.get("steps");
      const double m = x.get("mean_return", NAN);
      if (std::isfinite(m)) ret += m, ++rets;
    }
  }
  char buf[512], mean[48];
  if (rets > 0)
    std::snprintf(mean, sizeof mean, "return %.1f", ret / rets);
  else
    std::snprintf(mean, sizeof mean, "no episode finished yet");
  std::snprintf(buf, sizeof buf,
                "[%7.0fs] inserted %.0f  worker steps %.0f  %s  updates %.0f (%.0f/s)  policy v%.0f  "
                "buffer %.0f/%.0f  workers %d/%d",
                wall, inserted, steps, mean, updates, ups, version, size, capacity, seen_workers, workers);
  return buf;
}

}  // namespace

std::vector<std::string> plane_security_problems(const std::string& dir, const std::string& discovery_server) {
  std::vector<std::string> problems;
  for (const char* role : kPlaneRoles) {
    bus::BusOptions b;
    b.security_dir = dir, b.identity = role, b.discovery_server = discovery_server;
    if (!discovery_server.empty())
      for (const std::string& e : b.validate())
        if (e.find("DDS-Security") != std::string::npos) return {e};
    if (Status st = b.check_security(); !st && std::find(problems.begin(), problems.end(), st.message()) == problems.end())
      problems.push_back(st.message());  // the CA's, once for all roles
  }
  return problems;
}

int run_plane(const PlaneLaunch& l, const std::function<bool()>& before_start, const PlaneHooks& hooks) {
  const char* who = hooks.who.empty() ? kWho : hooks.who.c_str();
  auto say = [&](const std::string& line) {
    if (hooks.say) return hooks.say(line);
    std::printf("%s\n", line.c_str());
    std::fflush(stdout);
  };
  const int obs = l.env.ep_encoding == "onehot" ? 13 : 10;
  std::vector<std::string> problems;
  if (l.workers < 1 || l.workers > 256) problems.push_back("--workers must be in [1, 256], got " + std::to_string(l.workers));
  const int batch = l.tqc.batch_size;
  if (batch > 1024 || batch * obs > 16384)
    problems.push_back("--batch must be at most 1024 and batch x observation size at most 16384 (the SampleBatch bound), got " +
                       std::to_string(batch));
  if (l.publish_every < 1) problems.push_back("--publish-every must be >= 1");
  // The services' own bounds, checked here so that a refused start writes nothing.
  if (l.envs > 4096) problems.push_back("--envs must be at most 4096 per worker with --workers, got " + std::to_string(l.envs));
  if (l.buffer > (std::int64_t{1} << 28))
    problems.push_back("--buffer must be at most 2^28 with --workers (the buffer service's), got " + std::to_string(l.buffer));
  if (l.bus.domain_id < 0 || l.bus.domain_id > 232) problems.push_back("--domain must be in [0, 232]");
  Plane p{l, {}, (fs::path(l.run_dir) / "logs").string()};
  std::string bins[3];
  const char* names[3] = {"replay_buffer", "learner", "sim_worker"};
  for (int i = 0; i < 3; ++i) {
    bins[i] = service_binary(names[i]);
    if (bins[i].empty()) problems.push_back(std::string("cannot find the ") + names[i] + " binary (set RDIP_SERVICE_DIR)");
  }
  const bool has_ckpt = fs::exists(fs::path(l.run_dir) / "agent.ckpt");
  if (const std::string held = trainer::run_file_in(l.run_dir); !l.resume && !held.empty())
    problems.push_back("run directory '" + l.run_dir + "' already holds a run ('" + held + "'): " +
                       (has_ckpt ? "resume it (--resume) or choose another"
                                 : "one that never checkpointed (no agent.ckpt): remove its files or choose another"));
  if (l.resume && !has_ckpt) problems.push_back("nothing to resume in '" + l.run_dir + "' (no agent.ckpt)");
  if (!l.bus.security_dir.empty())  // every role's files, before any of them starts
    for (const std::string& e : plane_security_problems(l.bus.security_dir, "")) problems.push_back(e);
  if (!problems.empty()) {
    report_error(who, join_problems(problems));
    return kBadInput;
  }
  // The plane's own participant first: a bus it cannot join writes nothing into the run directory.
  bus::BusOptions mo = l.bus;
  mo.name = "rdip_train";
  mo.identity = "monitor";
  auto monitor = PlaneMonitor::create(mo);
  if (!monitor) {
    report_error(who, monitor.message());
    return kBadInput;
  }
  if (!before_start()) return kOutputFailed;
  std::error_code ec;
  fs::create_directories(p.logs, ec);
  if (ec) {
    report_error(who, "cannot create '" + p.logs + "': " + ec.message());
    return kOutputFailed;
  }

  auto with_bus = [&](std::vector<std::string> a, const char* identity) {
    bus::BusOptions b = l.bus;
    b.identity = identity;
    const std::vector<std::string> flags = bus::bus_argv(b);
    a.insert(a.begin() + 1, flags.begin(), flags.end());
    return a;
  };
  // Real-valued options reach the services as the exact values given (std::to_string keeps six
  // decimals: 4e-7 became 0.000000).
  const auto num = [](double x) { return format_number(x, 17); };
  const double spi = l.updates_per_step * batch;
  const int publish_batch = 256;
  const double tolerance = spi * publish_batch * 2.0 * l.workers + 16.0 * batch;
  const std::int64_t min_size = std::max<std::int64_t>(l.learning_starts, batch);
  p.children.push_back({Role::kBuffer, "replay_buffer",
                        with_bus({bins[0], "--capacity", std::to_string(l.buffer), "--obs-size", std::to_string(obs),
                                  "--min-size", std::to_string(min_size), "--samples-per-insert", num(spi),
                                  "--tolerance", num(tolerance), "--seed", std::to_string(l.seed),
                                  "--snapshot", (fs::path(l.run_dir) / "buffer.snapshot").string(),
                                  "--snapshot-every", num(l.checkpoint_every)},
                                 "buffer")});
  if (l.prioritized) {
    std::vector<std::string>& b = p.children.back().argv;
    b.insert(b.end(), {"--prioritized", "--per-alpha", num(l.per_alpha), "--per-beta",
                       num(l.per_beta), "--per-beta-updates", std::to_string(l.per_beta_updates),
                       "--per-eps", num(l.per_eps)});
  }
  std::vector<std::string> learner = learner_args(l);
  learner.insert(learner.begin(), bins[1]);
  p.children.push_back({Role::kLearner, "learner", with_bus(learner, "learner")});
  for (int k = 0; k < l.workers; ++k) {
    std::vector<std::string> w = {bins[2], "--index", std::to_string(k), "--envs", std::to_string(l.envs), "--seed",
                                  std::to_string(l.seed), "--actor-hidden", join(l.tqc.actor_hidden), "--publish-batch",
                                  std::to_string(publish_batch)};
    const std::vector<std::string> env = env_argv(l.env);
    w.insert(w.end(), env.begin(), env.end());
    // Its counters across restarts (and --resume): a restarted worker's steps never go back.
    w.insert(w.end(), {"--state", (fs::path(l.run_dir) / ("sim_worker_" + std::to_string(k) + ".state")).string()});
    if (l.lqr_catch) {
      const control::PolicyControllerOptions& k = l.catching;
      w.insert(w.end(), {"--lqr-catch", "--catch-rule", k.rule == control::CatchRule::kLevel ? "level" : "box",
                         "--catch-angle", num(k.catch_angle), "--catch-rate", num(k.catch_rate), "--catch-level",
                         num(k.catch_level), "--catch-targets", join(l.catch_targets)});
      if (!l.catch_params_path.empty()) w.insert(w.end(), {"--catch-params", l.catch_params_path});
    }
    p.children.push_back({Role::kWorker, "sim_worker/" + std::to_string(k), with_bus(w, "worker")});
  }

  g_stop.store(false);
  if (hooks.handle_signals) {
    std::signal(SIGINT, on_plane_signal);
    std::signal(SIGTERM, on_plane_signal);
  }
  for (auto& c : p.children)
    if (!p.start(c)) {
      report_error(who, "cannot start " + c.argv[0]);
      p.stop_all();
      return kOutputFailed;
    }
  p.write_pids();
  say("training plane: buffer, learner and " + std::to_string(l.workers) + " workers on domain " + std::to_string(l.bus.domain_id) +
      (l.bus.security_dir.empty() ? "" : ", DDS-Security from " + l.bus.security_dir) + "; logs in " + p.logs);

  std::ofstream csv(fs::path(l.run_dir) / "plane_progress.csv", std::ios::app);
  if (csv.tellp() == 0) csv << PlaneMonitor::csv_header() << "\n";
  const auto t0 = clock::now();
  auto last_progress = clock::now(), last_poll = clock::now();
  int exit_code = kOk;
  bool learner_done = false, halted = false;
  while (!g_stop.load() && !learner_done && !halted) {
    (*monitor)->poll(100);
    int status = 0;
    for (pid_t pid; (pid = ::waitpid(-1, &status, WNOHANG)) > 0;) {
      for (auto& c : p.children) {
        if (c.pid != pid) continue;
        c.pid = -1;
        const bool config_error = WIFEXITED(status) && WEXITSTATUS(status) == kBadInput;
        if (c.role == Role::kLearner) {
          if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
            learner_done = true;
          } else if (config_error) {
            report_error(who, "the learner " + describe(status) + " (see " + p.log_of(c) + ")");
            exit_code = kBadInput;
          } else if (!p.restart_learner(c, status)) {
            exit_code = kSimulationFailed;
          }
        } else if (config_error) {
          report_error(who, c.name + " refused its configuration (see " + p.log_of(c) + ")");
          exit_code = kBadInput;
        } else if ((c.quick_failures = seconds_since(c.started) < 2 ? c.quick_failures + 1 : 0) >= 5) {
          report_error(who, c.name + " died 5 times in a row within 2 s of starting: giving up (see " + p.log_of(c) + ")");
          exit_code = kSimulationFailed;
        } else {
          // A process killed by a signal could not delete its participant. rdip's profiles use no
          // shared memory (deploy/qos), but a QoS file that adds it leaves the dead process's
          // files: remove them (Fast DDS's own tool only removes those no live process holds).
          if (WIFSIGNALED(status) && fs::exists("/usr/bin/fastdds")) {
            Child clean{Role::kWorker, "shm_clean", {"/usr/bin/fastdds", "shm", "clean"}};
            if (const pid_t cp = spawn(clean, p.log_of(clean)); cp > 0) ::waitpid(cp, nullptr, 0);
          }
          say(c.name + " " + describe(status) + ": restarting it (restart " + std::to_string(++c.restarts) + ")");
          if (!p.start(c)) exit_code = kOutputFailed;
          p.write_pids();
        }
      }
    }
    if (exit_code != kOk) break;
    if (hooks.on_poll && seconds_since(last_poll) >= 0.5) {
      last_poll = clock::now();
      halted = !hooks.on_poll((*monitor)->reports());
    }
    if (seconds_since(last_progress) >= l.progress_every) {
      last_progress = clock::now();
      const auto r = (*monitor)->reports();
      if (!hooks.on_poll) say(progress_line(seconds_since(t0), r, l.workers));
      csv << PlaneMonitor::csv_rows(seconds_since(t0), r) << std::flush;
    }
  }
  say("training plane: stopping (workers, then learner checkpoint, then buffer snapshot)");
  p.stop_all();
  p.write_pids();
  if (hooks.handle_signals) {
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
  }
  (*monitor)->poll(10);
  const auto r = (*monitor)->reports();
  say(progress_line(seconds_since(t0), r, l.workers));
  if (exit_code != kOk || hooks.on_poll) return exit_code;
  if (learner_done) {
    std::printf("done: the learner reached %lld transitions; policy %s/policy.rdpol\n", static_cast<long long>(l.steps),
                l.run_dir.c_str());
  } else {
    std::printf("stopped; continue with: rdip train --resume --run-dir %s\n", l.run_dir.c_str());
  }
  return kOk;
}

}  // namespace rdip::cli
