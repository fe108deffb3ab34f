#include "trainer/local_trainer.h"

#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <optional>

#include "control/batch_catch.h"
#include "core/binary_io.h"
#include "core/format.h"
#include "env/batch_env.h"
#include "policy/policy.h"
#include "replay/replay_store.h"
#include "trainer/demos.h"
#include "trainer/learn_step.h"
#include "tqc/agent.h"
#include "tqc/export.h"

namespace rdip::trainer {

namespace fs = std::filesystem;

std::vector<std::string> TrainConfig::validate() const {
  std::vector<std::string> p = env.validate();
  tqc::TqcOptions t = tqc;
  t.obs_size = policy::observation_size(env.ep_encoding);
  t.act_size = env::BatchEnv::kActionSize;
  for (auto& s : t.validate()) p.push_back(s);
  if (num_envs < 1 || num_envs > kMaxEnvs)
    p.push_back("num_envs must be in [1, " + std::to_string(kMaxEnvs) + "], got " + std::to_string(num_envs));
  if (replay_capacity > kMaxReplayCapacity)
    p.push_back("replay_capacity must be at most 2^28, got " + std::to_string(replay_capacity));
  if (total_steps < 1) p.push_back("total_steps must be >= 1");
  if (update_threads < 1 || update_threads > kMaxUpdateThreads)
    p.push_back("update_threads must be in [1, " + std::to_string(kMaxUpdateThreads) + "], got " +
                std::to_string(update_threads));
  if (learning_starts < 0) p.push_back("learning_starts must be >= 0");
  // Bounded: one step's updates run to the end before a stop is seen.
  if (!(updates_per_step > 0 && updates_per_step <= 64))
    p.push_back("updates_per_step must be in (0, 64], got " + format_number(updates_per_step));
  if (per.enabled)
    for (auto& s : per.validate()) p.push_back(s);
  if (replay_capacity < tqc.batch_size)
    p.push_back("replay_capacity must be >= batch_size (" + std::to_string(tqc.batch_size) + ")");
  if (run_dir.empty()) p.push_back("run_dir must be given");
  if (!(checkpoint_every_s > 0)) p.push_back("checkpoint_every_s must be > 0");
  if (candidate_every < 0) p.push_back("candidate_every must be >= 0");
  if (!(progress_every_s > 0)) p.push_back("progress_every_s must be > 0");
  if (return_window < 1) p.push_back("return_window must be >= 1");
  if (!demos.empty()) {
    if (!(demo_fraction > 0 && demo_fraction < 1))
      p.push_back("demo_fraction must be in (0, 1), got " + std::to_string(demo_fraction));
    if (per.enabled) p.push_back("demonstrations are mixed into uniform replay only (not with prioritized replay)");
  } else if (tqc.bc_weight > 0) {
    p.push_back("bc_weight needs demonstrations (demos) to clone");
  }
  if (actor_freeze < 0) p.push_back("actor_freeze must be >= 0, got " + std::to_string(actor_freeze));
  // The freeze counts the agent's updates from 0: a policy file's fresh agent, not a checkpoint's.
  const bool from_policy = fs::path(init_from).extension() == ".rdpol";
  if (actor_freeze > 0 && !from_policy)
    p.push_back("actor_freeze is for a run started from a policy file (init_from POLICY.rdpol)");
  if (!(init_log_std >= tqc.log_std_min && init_log_std <= tqc.log_std_max))
    p.push_back("init_log_std must be in [log_std_min, log_std_max], got " + std::to_string(init_log_std));
  if (lqr_catch) {
    for (auto& s : catch_options.validate()) p.push_back(s);
    if (catch_targets.empty()) p.push_back("catch_targets must name at least one EP");
    for (int t : catch_targets)
      if (t < 0 || t > 3) p.push_back("catch_targets must be EPs 0..3, got " + std::to_string(t));
  }
  return p;
}

std::string ProgressRow::csv_header_without_bc() {
  return "wall_s,steps,episodes,updates,mean_return,critic_loss,actor_loss,alpha,q_mean,entropy,"
         "updates_per_s,steps_per_s,nonfinite";
}

std::string ProgressRow::csv_header() { return csv_header_without_bc() + ",bc_error"; }

std::string ProgressRow::csv(bool with_bc) const {
  char buf[512];
  std::snprintf(buf, sizeof buf, "%.3f,%lld,%lld,%lld,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.4g,%.4g,%lld",
                wall_s, static_cast<long long>(steps), static_cast<long long>(episodes),
                static_cast<long long>(updates), mean_return, critic_loss, actor_loss, alpha,
                q_mean, entropy, updates_per_s, steps_per_s, static_cast<long long>(nonfinite));
  std::string s = buf;
  if (with_bc) {
    std::snprintf(buf, sizeof buf, ",%.6g", bc_error);
    s += buf;
  }
  return s;
}

std::string ProgressRow::line() const {
  char buf[512];
  char ret[48];
  if (std::isfinite(mean_return))
    std::snprintf(ret, sizeof ret, "return %.1f", mean_return);
  else
    std::snprintf(ret, sizeof ret, "no episode finished yet");
  std::snprintf(buf, sizeof buf,
                "[%7.0fs] steps %lld  episodes %lld  %s  updates %lld (%.0f/s)  "
                "critic %.4g  actor %.4g  alpha %.3g  q %.3g",
                wall_s, static_cast<long long>(steps), static_cast<long long>(episodes), ret,
                static_cast<long long>(updates), updates_per_s, critic_loss, actor_loss, alpha, q_mean);
  std::string s = buf;
  if (bc_error > 0) {
    std::snprintf(buf, sizeof buf, "  bc %.3g", bc_error);
    s += buf;
  }
  return s;
}

struct LocalTrainer::Impl {
  TrainConfig cfg;
  env::BatchEnv env;
  replay::ReplayStore store;
  tqc::Agent agent;
  Rng explore;
  std::int64_t steps = 0, episodes = 0;
  double update_credit = 0;
  std::deque<float> returns;
  double wall_before = 0;  // wall time of earlier sessions of this run
  std::atomic<bool> stop{false};

  // With cfg.lqr_catch: the catching LQR and one switch per instance.
  std::optional<control::BatchCatch> catching;

  // With cfg.demos: all their transitions, and how many of each minibatch come from them.
  std::optional<replay::ReplayStore> demo_store;
  DemoMix demo_mix;

  Impl(const TrainConfig& c, env::BatchEnv e, replay::ReplayStore s, tqc::Agent a)
      : cfg(c), env(std::move(e)), store(std::move(s)), agent(std::move(a)), explore(c.env.seed ^ 0x5eed) {}

  // The actions the environment receives: the policy's, or the LQR's where the switch is on.
  void apply_catch(const float* actions, float* applied) {
    if (catching)
      catching->apply(env, actions, applied);
    else
      std::copy_n(actions, env.size() * env::BatchEnv::kActionSize, applied);
  }

  std::string path(const char* name) const { return (fs::path(cfg.run_dir) / name).string(); }

  double mean_return() const {
    if (returns.empty()) return NAN;
    double s = 0;
    for (float r : returns) s += r;
    return s / static_cast<double>(returns.size());
  }

  // trainer.state format: 1 before prioritized replay, 2 with the store's priority section, 3
  // with the catch switches (a run with --lqr-catch resumes mid-episode exactly; from 1 and 2
  // every switch resumes off).
  static constexpr std::uint32_t kStateVersion = 3;

  void save_state(BinaryWriter& w, double wall) const {
    w.put<std::uint32_t>(kStateVersion);
    w.put<std::int64_t>(agent.updates());
    w.put(steps);
    w.put(episodes);
    w.put(update_credit);
    w.put(wall);
    w.put(explore.state());
    const std::vector<float> r(returns.begin(), returns.end());
    w.put_vector(r);
    env.save(w);
    store.save(w);
    w.put_vector(catching ? catching->states() : std::vector<std::uint8_t>{});
  }

  Status load_state(const std::string& file) {
    auto bytes = read_file(file);
    if (!bytes) return Error{bytes.message()};
    BinaryReader r(std::move(*bytes), file);
    std::uint32_t version = 0;
    std::int64_t updates = 0;
    Rng::State st{};
    std::vector<float> rets;
    Status s = r.get(version);
    if (s && (version < 1 || version > 3))
      return Error{file + ": format version " + std::to_string(version) + ", this build reads 1 to 3"};
    if (s) s = r.get(updates);
    if (s && updates != agent.updates())
      return Error{file + " belongs with " + std::to_string(updates) + " updates but agent.ckpt has " +
                   std::to_string(agent.updates()) + " (interrupted checkpoint?)"};
    if (s) s = r.get(steps);
    if (s) s = r.get(episodes);
    if (s) s = r.get(update_credit);
    if (s) s = r.get(wall_before);
    if (s) s = r.get(st);
    if (s) s = r.get_vector(rets, 1u << 20);
    if (s) s = env.load(r);
    if (s) s = store.load(r, version == 1 ? 1 : 2);  // trainer.state 1 holds a replay snapshot of format 1
    std::vector<std::uint8_t> switches;
    if (s && version >= 3) s = r.get_vector(switches, 1u << 20);
    if (!s) return s;
    if (catching && !switches.empty())
      if (Status c = catching->restore(switches); !c) return Error{file + ": " + c.message()};
    explore.set_state(st);
    returns.assign(rets.begin(), rets.end());
    return Status::Ok();
  }

  // The pair (agent.ckpt, trainer.state) replaces the last one whole (tqc::save_checkpoint_pair).
  Status checkpoint(double wall) {
    BinaryWriter w;
    save_state(w, wall);
    if (auto s = tqc::save_checkpoint_pair(agent, path("agent.ckpt"), path("trainer.state"), w.bytes()); !s) return s;
    return export_policy();
  }

  // The deterministic policy now, as policy.rdpol holds it.
  policy::Policy deterministic_policy() const {
    policy::PolicyInfo info;
    info.ep_encoding = cfg.env.ep_encoding;
    info.rate_scale = static_cast<float>(cfg.env.rate_scale);
    info.u_max = static_cast<float>(cfg.env.u_max);
    char notes[256];
    std::snprintf(notes, sizeof notes, "rdip train --local: %lld steps, %lld updates, mean return %.1f",
                  static_cast<long long>(steps), static_cast<long long>(agent.updates()), mean_return());
    info.notes = notes;
    return tqc::export_policy(agent, info);
  }

  Status export_policy() const {
    const std::vector<std::uint8_t> bytes = deterministic_policy().serialize();
    if (cfg.keep_policies) {
      std::error_code ec;
      fs::create_directories(path("policies"), ec);
      if (ec) return Error{"cannot create '" + path("policies") + "': " + ec.message()};
      char name[64];
      std::snprintf(name, sizeof name, "policies/policy-%09lld.rdpol", static_cast<long long>(agent.updates()));
      if (auto s = write_file_atomically(path(name), bytes); !s) return s;
    }
    return write_file_atomically(path("policy.rdpol"), bytes);
  }
};

std::string run_file_in(const std::string& run_dir) {
  for (const char* name : {"agent.ckpt", "trainer.state", "learner.state", "learner.args", "buffer.snapshot", "progress.csv",
                           "plane_progress.csv", "train_args.txt", "policy.rdpol", "policies"}) {
    const fs::path p = fs::path(run_dir) / name;
    if (fs::exists(p)) return p.string();
  }
  return "";
}

Result<LocalTrainer> LocalTrainer::create(const TrainConfig& config, bool resume) {
  if (auto problems = config.validate(); !problems.empty())
    return Error{"training config: " + join_problems(problems)};
  std::error_code ec;
  fs::create_directories(config.run_dir, ec);
  if (ec) return Error{"cannot create run directory '" + config.run_dir + "': " + ec.message()};
  const fs::path ckpt = fs::path(config.run_dir) / "agent.ckpt";
  if (const std::string held = run_file_in(config.run_dir); !resume && !held.empty())
    return Error{"run directory '" + config.run_dir + "' already holds a run ('" + held + "'): " +
                 (fs::exists(ckpt) ? "resume it (--resume) or choose another"
                                   : "one that never checkpointed (no agent.ckpt): remove its files or choose another")};

  auto env = env::BatchEnv::create(config.env, config.num_envs);
  if (!env) return Error{env.message()};
  TrainConfig cfg = config;
  cfg.tqc.obs_size = env->obs_size();
  cfg.tqc.act_size = env::BatchEnv::kActionSize;
  auto store = replay::ReplayStore::create({cfg.tqc.obs_size, cfg.tqc.act_size},
                                           static_cast<std::size_t>(cfg.replay_capacity), cfg.per);
  if (!store) return Error{store.message()};
  auto agent = tqc::Agent::create(cfg.tqc);
  if (!agent) return Error{agent.message()};
  agent->set_threads(cfg.update_threads);
  auto impl = std::make_unique<Impl>(cfg, std::move(*env), std::move(*store), std::move(*agent));
  if (cfg.lqr_catch) {
    auto c = control::BatchCatch::create(cfg.env, cfg.num_envs, cfg.catch_options, cfg.catch_targets);
    if (!c) return Error{c.message()};
    impl->catching.emplace(std::move(*c));
  }
  if (!cfg.demos.empty()) {
    // Two passes, so that only one file is held beside the store: check and count, then copy; a
    // file whose contents differ between the passes (rewritten meanwhile) is refused.
    auto load_checked = [&](const std::string& f) -> Result<Demos> {
      auto d = load_demos(f);
      if (!d) return Error{"demos: " + d.message()};
      if (d->labels_only)
        return Error{"demos: " + f + " holds labels only (rdip-lab demos --label-only: the deployed controller's "
                     "transitions, not the teacher's): give it to rdip-lab distill"};
      if (const std::string m = d->mismatch(cfg.env, cfg.tqc.obs_size); !m.empty())
        return Error{"demos: " + f + " does not fit this environment: " + m};
      return d;
    };
    std::vector<std::uint64_t> sums;
    std::size_t total = 0;
    for (const std::string& f : cfg.demos) {
      auto d = load_checked(f);
      if (!d) return Error{d.message()};
      sums.push_back(d->checksum());
      total += d->size();
    }
    if (total == 0) return Error{"demos: the files hold no transitions"};
    auto ds = replay::ReplayStore::create({cfg.tqc.obs_size, cfg.tqc.act_size}, total);
    if (!ds) return Error{ds.message()};
    for (std::size_t k = 0; k < cfg.demos.size(); ++k) {
      auto d = load_checked(cfg.demos[k]);
      if (!d) return Error{d.message()};
      if (d->checksum() != sums[k]) return Error{"demos: " + cfg.demos[k] + " changed while it was read; start again"};
      const std::size_t O = static_cast<std::size_t>(d->obs_size), A = static_cast<std::size_t>(d->act_size);
      for (std::size_t i = 0; i < d->size(); ++i)
        (void)ds->add(&d->obs[i * O], &d->act[i * A], d->reward[i], &d->next_obs[i * O], d->terminal[i] > 0.5f);
    }
    impl->demo_store.emplace(std::move(*ds));
    impl->demo_mix = {&*impl->demo_store,
                      std::max(1, static_cast<int>(std::lround(cfg.demo_fraction * cfg.tqc.batch_size)))};
  }
  if (!resume && !cfg.init_from.empty()) {
    fs::path from = cfg.init_from;
    if (from.extension() == ".rdpol") {
      auto policy = policy::Policy::load(from.string());
      if (!policy) return Error{"init_from: " + policy.message()};
      if (policy->info().ep_encoding != cfg.env.ep_encoding ||
          std::abs(policy->info().rate_scale - cfg.env.rate_scale) > 1e-6 * cfg.env.rate_scale ||
          std::abs(policy->info().u_max - cfg.env.u_max) > 1e-6 * cfg.env.u_max)
        return Error{"init_from: " + from.string() + " observes or acts otherwise than this run (its EP encoding, "
                     "rate_scale " + std::to_string(policy->info().rate_scale) + ", u_max " +
                     std::to_string(policy->info().u_max) + ")"};
      if (auto s = tqc::init_actor(impl->agent, *policy, cfg.init_log_std); !s)
        return Error{"init_from: " + from.string() + ": " + s.message()};
    } else {
      if (fs::is_directory(from)) from /= "agent.ckpt";
      if (!fs::exists(from)) return Error{"init_from: no agent checkpoint at '" + from.string() + "'"};
      if (auto s = impl->agent.load_checkpoint(from.string()); !s) return Error{"init_from: " + s.message()};
    }
  }
  if (resume) {
    if (Status s = tqc::recover_checkpoint_pair(ckpt.string(), impl->path("trainer.state")); !s) return Error{s.message()};
    if (!fs::exists(ckpt)) return Error{"nothing to resume in '" + config.run_dir + "' (no agent.ckpt)"};
    if (auto s = impl->agent.load_checkpoint(ckpt.string()); !s) return Error{s.message()};
    if (auto s = impl->load_state(impl->path("trainer.state")); !s) return Error{"cannot resume: " + s.message()};
    if (impl->steps >= cfg.total_steps)
      return Error{"the run in '" + config.run_dir + "' already has " + std::to_string(impl->steps) +
                   " steps: give a total above it (--steps)"};
  }
  return LocalTrainer(std::move(impl));
}

LocalTrainer::LocalTrainer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
LocalTrainer::~LocalTrainer() = default;
LocalTrainer::LocalTrainer(LocalTrainer&&) noexcept = default;
LocalTrainer& LocalTrainer::operator=(LocalTrainer&&) noexcept = default;
void LocalTrainer::stop() { impl_->stop.store(true); }

Result<TrainSummary> LocalTrainer::run(const std::function<void(const ProgressRow&)>& on_progress,
                                       const CandidateFn& on_candidate) {
  Impl& m = *impl_;
  const TrainConfig& c = m.cfg;
  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(clock::now() - t0).count(); };
  const int N = m.env.size(), O = m.env.obs_size(), A = env::BatchEnv::kActionSize;
  std::vector<float> obs(static_cast<std::size_t>(N) * O), actions(static_cast<std::size_t>(N) * A),
      applied(actions.size());
  env::StepOutput out;
  LearnBuffers learn;
  tqc::UpdateStats st;

  const bool fresh_csv = !fs::exists(m.path("progress.csv"));
  bool csv_with_bc = true;  // a run resumed from before the bc_error column keeps its columns
  if (!fresh_csv) {
    std::ifstream old(m.path("progress.csv"));
    std::string header;
    std::getline(old, header);
    csv_with_bc = header != ProgressRow::csv_header_without_bc();
  }
  std::ofstream csv(m.path("progress.csv"), std::ios::app);
  if (!csv) return Error{"cannot write '" + m.path("progress.csv") + "'"};
  if (fresh_csv) csv << ProgressRow::csv_header() << "\n";

  double last_progress = 0, last_checkpoint = 0;
  std::int64_t steps_mark = m.steps, updates_mark = m.agent.updates();
  auto report = [&](double now) {
    ProgressRow row;
    row.wall_s = m.wall_before + now;
    row.steps = m.steps;
    row.episodes = m.episodes;
    row.updates = m.agent.updates();
    row.mean_return = m.mean_return();
    row.critic_loss = st.critic_loss, row.actor_loss = st.actor_loss, row.alpha = st.alpha, row.bc_error = st.bc_error;
    row.q_mean = st.q_mean, row.entropy = st.entropy;
    const double dt = std::max(1e-9, now - last_progress);
    row.updates_per_s = static_cast<double>(row.updates - updates_mark) / dt;
    row.steps_per_s = static_cast<double>(m.steps - steps_mark) / dt;
    row.nonfinite = static_cast<std::int64_t>(m.env.stats().nonfinite_resets);
    steps_mark = m.steps, updates_mark = row.updates, last_progress = now;
    csv << row.csv(csv_with_bc) << "\n" << std::flush;
    if (on_progress) on_progress(row);
  };

  while (m.steps < c.total_steps && !m.stop.load()) {
    std::copy_n(m.env.observations(), obs.size(), obs.data());
    if (m.steps < c.learning_starts && c.init_from.empty()) {
      for (auto& a : actions) a = static_cast<float>(m.explore.uniform(-1, 1));
    } else {
      m.agent.act(obs.data(), N, actions.data(), false, m.explore);
    }
    m.apply_catch(actions.data(), applied.data());
    m.env.step(applied.data(), out);
    for (int i = 0; i < N; ++i) {
      if (m.catching && out.done(i)) m.catching->episode_ended(i);  // a new episode
      if (out.end[i] == env::EndReason::kNonFinite) continue;  // counted by the environment
      (void)m.store.add(obs.data() + i * O, actions.data() + i * A, out.reward[i],
                        out.next_obs.data() + i * O, out.terminal(i));
      if (out.done(i)) {
        ++m.episodes;
        m.returns.push_back(out.episode_return[i]);
        if (static_cast<int>(m.returns.size()) > c.return_window) m.returns.pop_front();
      }
    }
    m.steps += N;
    if (m.steps >= c.learning_starts && m.store.size() >= static_cast<std::size_t>(c.tqc.batch_size)) {
      m.update_credit += N * c.updates_per_step;
      while (m.update_credit >= 1.0) {  // all of them: a stop between steps keeps the resume exact
        m.agent.set_actor_frozen(m.agent.updates() < c.actor_freeze);
        if (auto s = learn_step(m.store, m.agent, m.explore, c.per, learn, &st, m.demo_mix); !s) return Error{s.message()};
        m.update_credit -= 1.0;
      }
    }
    // A candidate at the first step at or past each multiple of candidate_every: at step counts
    // alone, so that a resumed run makes the same ones.
    if (on_candidate && c.candidate_every > 0 && m.steps / c.candidate_every > (m.steps - N) / c.candidate_every) {
      auto stop_here = on_candidate(m.deterministic_policy(), m.steps, m.agent.updates());
      if (!stop_here) return Error{stop_here.message()};
      if (*stop_here) m.stop.store(true);
    }
    const double now = elapsed();
    if (now - last_progress >= c.progress_every_s) report(now);
    if (now - last_checkpoint >= c.checkpoint_every_s) {
      if (auto s = m.checkpoint(m.wall_before + now); !s) return Error{"checkpoint: " + s.message()};
      last_checkpoint = now;
    }
  }
  const double now = elapsed();
  report(now);
  if (auto s = m.checkpoint(m.wall_before + now); !s) return Error{"checkpoint: " + s.message()};
  TrainSummary sum;
  sum.steps = m.steps;
  sum.episodes = m.episodes;
  sum.updates = m.agent.updates();
  sum.mean_return = m.mean_return();
  sum.stopped_early = m.steps < c.total_steps;
  sum.wall_s = m.wall_before + now;
  return sum;
}

}  // namespace rdip::trainer
