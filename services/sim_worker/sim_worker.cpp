#include "sim_worker.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <thread>

#include <unistd.h>

#include "bus/heartbeat.h"
#include "bus/plane.h"
#include "bus/policy_chunks.h"
#include "control/batch_catch.h"
#include "core/binary_io.h"
#include "core/format.h"
#include "core/rng.h"
#include "env/batch_env.h"
#include "fastdds/healthPubSubTypes.h"
#include "fastdds/trainPubSubTypes.h"
#include "delivery.h"
#include "model/cvode_check.h"
#include "tqc/agent.h"

namespace rdip::sim_worker {

namespace {
using clock = std::chrono::steady_clock;
double seconds_since(clock::time_point t) { return std::chrono::duration<double>(clock::now() - t).count(); }
constexpr int kReturnWindow = 100;
constexpr std::uint64_t kStateMagic = 0x31545357'50494452ULL;  // "RDIPWST1"
}  // namespace

std::vector<std::string> WorkerConfig::validate() const {
  std::vector<std::string> p = bus.validate();
  for (auto& s : env.validate()) p.push_back("env: " + s);
  if (index < 0 || index > 9999) p.push_back("index must be in [0, 9999], got " + std::to_string(index));
  if (num_envs < 1 || num_envs > 4096) p.push_back("num_envs must be in [1, 4096], got " + std::to_string(num_envs));
  const int obs = policy::observation_size(env.ep_encoding);
  const int max_batch = static_cast<int>(std::min(idl::kMaxTransitionsPerBatch, 8192 / static_cast<std::uint32_t>(obs)));
  if (publish_batch < 1 || publish_batch > max_batch)
    p.push_back("publish_batch must be in [1, " + std::to_string(max_batch) + "] (TransitionBatch bound), got " +
                std::to_string(publish_batch));
  if (actor_hidden.empty()) p.push_back("actor_hidden must list at least one layer size");
  for (int h : actor_hidden)
    if (h < 1) p.push_back("actor_hidden sizes must be >= 1");
  if (!(cvode_fraction >= 0 && cvode_fraction <= 1)) p.push_back("cvode_fraction must be in [0, 1]");
  if (!(cvode_seconds > 0 && cvode_seconds <= 3600)) p.push_back("cvode_seconds must be in (0, 3600], got " + format_number(cvode_seconds));
  if (!(stats_every_s > 0)) p.push_back("stats_every_s must be > 0");
  if (max_steps < 0) p.push_back("max_steps must be >= 0");
  if (max_unacked < 1 || max_unacked > 256) p.push_back("max_unacked must be in [1, 256], got " + std::to_string(max_unacked));
  if (!(resend_after_s > 0 && resend_after_s <= 3600)) p.push_back("resend_after_s must be in (0, 3600]");
  if (!(ack_wait_s >= 0 && ack_wait_s <= 3600)) p.push_back("ack_wait_s must be in [0, 3600]");
  if (!state_path.empty()) {
    const auto dir = std::filesystem::path(state_path).parent_path();
    if (!dir.empty() && !std::filesystem::is_directory(dir)) p.push_back("state_path's folder '" + dir.string() + "' does not exist");
  }
  if (lqr_catch) {
    for (auto& s : catch_options.validate()) p.push_back("catch: " + s);
    if (catch_targets.empty()) p.push_back("catch_targets must name at least one EP");
    for (int t : catch_targets)
      if (t < 0 || t > 3) p.push_back("catch_targets must be EPs 0..3, got " + std::to_string(t));
  }
  return p;
}

struct SimWorker::Impl {
  WorkerConfig cfg;
  bus::Participant participant;
  Delivery delivery;
  bus::Reader<idl::PolicyWeights> policy;
  bus::Writer<idl::WorkerStats> stats_writer;
  bus::Writer<idl::Heartbeat> health;
  bus::Reader<idl::InsertFlow> flow;
  bool flow_open = true;
  env::BatchEnv env;
  tqc::Agent agent;
  model::Coefficients h;
  bus::PolicyAssembler assembler;
  std::optional<control::BatchCatch> catching;  // with cfg.lqr_catch
  std::uint32_t version = 0;  // the version acted with now
  Rng explore, check_rng;
  idl::TransitionBatch pending;
  std::uint64_t steps = 0, episodes = 0, heartbeats = 0;
  const std::atomic<bool>* stopping = nullptr;  // run()'s stop flag
  bool state_failed_said = false;
  std::deque<float> returns;
  idl::WorkerStats stats;
  // CVODE check recording per instance: start state, the episode's coefficients (its own with
  // param_spread) and held inputs, empty when not recording.
  struct Recording {
    bool on = false;
    model::State x0{};
    model::Coefficients h{};
    model::InputSignal input;
  };
  std::vector<Recording> rec;

  Impl(const WorkerConfig& c, bus::Participant p, Delivery d, bus::Reader<idl::PolicyWeights> pw,
       bus::Writer<idl::WorkerStats> s, bus::Writer<idl::Heartbeat> hb, bus::Reader<idl::InsertFlow> f, env::BatchEnv e,
       tqc::Agent a)
      : cfg(c), participant(std::move(p)), delivery(std::move(d)), policy(std::move(pw)), stats_writer(std::move(s)),
        health(std::move(hb)), flow(std::move(f)), env(std::move(e)), agent(std::move(a)), h(model::coefficients(c.env.params)),
        explore((c.env.seed + static_cast<std::uint64_t>(c.index)) ^ 0x5eed), check_rng(c.env.seed * 31 + c.index),
        rec(static_cast<std::size_t>(c.num_envs)) {
    pending.worker(cfg.name());
    pending.obs_size(static_cast<std::uint16_t>(env.obs_size()));
    pending.act_size(env::BatchEnv::kActionSize);
    stats.worker(cfg.name());
    for (int i = 0; i < cfg.num_envs; ++i) maybe_record(i);
  }

  double mean_return() const {
    if (returns.empty()) return NAN;
    double s = 0;
    for (float r : returns) s += r;
    return s / static_cast<double>(returns.size());
  }

  void maybe_record(int i) {
    Recording& r = rec[static_cast<std::size_t>(i)];
    r.on = cfg.cvode_fraction > 0 && check_rng.uniform() < cfg.cvode_fraction;
    // With latency the input changes inside an agent step, so the held inputs recorded here are
    // not what the model saw: no check then.
    if (cfg.env.latency_steps > 0) r.on = false;
    r.input.clear();
    if (r.on) r.x0 = env.state(i), r.h = cfg.env.spreads() ? model::coefficients(env.params(i)) : h;
  }

  void finish_recording(int i) {
    Recording& r = rec[static_cast<std::size_t>(i)];
    if (!r.on || r.input.empty()) return;
    r.on = false;
    model::DivergenceOptions o;
    o.dt = cfg.env.dt;
    o.sample = cfg.env.dt * cfg.env.substeps;
    const double duration = o.sample * static_cast<double>(r.input.size());
    auto rep = model::cvode_check(r.h, r.x0, r.input, duration, o);
    if (!rep) return;  // a CVODE failure is not the worker's to fix; the next check will tell
    stats.cvode_checks(stats.cvode_checks() + 1);
    stats.cvode_max_angle_error(rep->max_angle_error);
    stats.cvode_max_rate_error(rep->max_rate_error);
    if (rep->exceeded) stats.cvode_exceeded(stats.cvode_exceeded() + 1);
    // The reference's own error beside RK4's: a divergence it cannot judge is counted apart.
    stats.cvode_reference_error(rep->reference.error.angle);
    if (!rep->reference_judges_rk4) stats.cvode_unjudged(stats.cvode_unjudged() + 1);
  }

  // Sends the pending transitions (delivery.h: kept until acknowledged); waits while the buffer
  // holds inserts back.
  void flush(const std::atomic<bool>& stop) {
    if (pending.reward().empty()) return;
    pending.policy_version(version);
    // Held back while the buffer's rate limiter is closed; statistics go on meanwhile.
    for (take_flow(); !flow_open && !stop.load(); take_flow()) {
      tick();
      delivery.hold();
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    delivery.send(pending, [this] { tick_stats(); }, stop);
    pending.obs().clear(), pending.act().clear(), pending.reward().clear();
    pending.next_obs().clear(), pending.terminal().clear();
  }

  void take_flow() {
    idl::InsertFlow f;
    while (flow.take(f)) flow_open = f.open();
  }

  void take_policy() {
    idl::PolicyWeights w;
    while (policy.take(w)) (void)assembler.add(w);
  }

  // Applies the assembled version when it is newer than the one in use and fits the actor.
  void apply_policy() {
    if (assembler.version() <= version) return;
    auto& actor = agent.actor();
    const auto dims = actor.shape().dims();
    bool fits = assembler.params().size() == static_cast<std::size_t>(actor.num_params()) && assembler.dims().size() == dims.size();
    for (std::size_t i = 0; fits && i < dims.size(); ++i) fits = assembler.dims()[i] == static_cast<std::uint32_t>(dims[i]);
    if (!fits) {
      std::fprintf(stderr, "%s: policy version %u does not fit this worker's actor (check --actor-hidden); ignored\n",
                   cfg.name().c_str(), assembler.version());
      version = assembler.version();  // do not retry the same version
      return;
    }
    std::copy(assembler.params().begin(), assembler.params().end(), actor.params().data());
    version = assembler.version();
  }

  // Statistics when due, policy chunks and acknowledgements: called every step and while a write
  // is held back.
  clock::time_point last_stats = clock::now();
  std::uint64_t steps_mark = 0;
  void tick_stats() {
    take_policy();
    if (seconds_since(last_stats) >= cfg.stats_every_s) {
      publish_stats(seconds_since(last_stats), steps_mark, false);
      steps_mark = steps, last_stats = clock::now();
    }
  }
  void tick() {
    tick_stats();
    delivery.poll([this] { tick_stats(); }, *stopping);
  }

  // The counters a restarted worker resumes (WorkerConfig::state_path).
  Status load_state() {
    if (cfg.state_path.empty() || !std::filesystem::exists(cfg.state_path)) return Status::Ok();
    auto bytes = read_file(cfg.state_path);
    if (!bytes) return Error{bytes.message()};
    BinaryReader r(std::move(*bytes), cfg.state_path);
    std::uint64_t magic = 0;
    Status s = r.get(magic);
    if (s && magic != kStateMagic) return Error{cfg.state_path + ": not a sim_worker state file"};
    if (s) s = r.get(steps);
    if (s) s = r.get(episodes);
    steps_mark = steps;
    return s;
  }
  void save_state() {
    if (cfg.state_path.empty()) return;
    BinaryWriter w;
    w.put(kStateMagic), w.put(steps), w.put(episodes);
    if (auto s = write_file_atomically(cfg.state_path, w.bytes()); !s && !state_failed_said) {
      std::fprintf(stderr, "%s: cannot save its counters: %s\n", cfg.name().c_str(), s.message().c_str());
      state_failed_said = true;
    }
  }

  void publish_stats(double interval_s, std::uint64_t steps_before, bool stopping) {
    save_state();  // first: a count shown is a count a restart resumes from
    stats.stamp_ns(bus::monotonic_ns());
    stats.steps(steps);
    stats.episodes(episodes);
    stats.mean_return(mean_return());
    stats.policy_version(version);
    stats.latest_version(assembler.latest_seen());
    stats.steps_per_s(static_cast<double>(steps - steps_before) / std::max(1e-9, interval_s));
    stats.nonfinite_resets(env.stats().nonfinite_resets);
    (void)stats_writer.write(stats);
    (void)health.write(bus::next_heartbeat(cfg.name(), "sim_worker", heartbeats, stats.stamp_ns(), stopping));
  }
};

Result<std::unique_ptr<SimWorker>> SimWorker::create(const WorkerConfig& c) {
  if (auto p = c.validate(); !p.empty()) return Error{"sim worker config: " + join_problems(p)};
  env::EnvOptions eo = c.env;
  eo.seed = c.env.seed + static_cast<std::uint64_t>(c.index) * static_cast<std::uint64_t>(c.num_envs);
  auto e = env::BatchEnv::create(eo, c.num_envs);
  if (!e) return Error{e.message()};
  // Only the actor is used; the critics are the smallest the options allow.
  tqc::TqcOptions to;
  to.obs_size = e->obs_size();
  to.act_size = env::BatchEnv::kActionSize;
  to.actor_hidden = c.actor_hidden;
  to.critic_hidden = {1};
  to.n_critics = 1;
  to.n_quantiles = 1;
  to.quantiles_to_drop = 0;
  to.batch_size = 1;
  to.seed = c.env.seed + static_cast<std::uint64_t>(c.index);
  auto agent = tqc::Agent::create(to);
  if (!agent) return Error{agent.message()};
  bus::BusOptions bo = c.bus;
  bo.name = c.name();
  auto p = bus::Participant::create(bo);
  if (!p) return Error{p.message()};
  namespace pl = bus::plane;
  auto t = p->writer<idl::TransitionBatch, idl::TransitionBatchPubSubType>(pl::kTransitions, pl::kTransitionsWriter);
  auto ack = p->reader<idl::InsertAck, idl::InsertAckPubSubType>(pl::kInsertAck, pl::kStatsReader);
  auto pw = p->reader<idl::PolicyWeights, idl::PolicyWeightsPubSubType>(pl::kPolicy, pl::kPolicyReader);
  auto s = p->writer<idl::WorkerStats, idl::WorkerStatsPubSubType>(pl::kWorkerStats, pl::kStatsWriter);
  auto hb = p->writer<idl::Heartbeat, idl::HeartbeatPubSubType>(pl::kHealth, pl::kStatsWriter);
  auto f = p->reader<idl::InsertFlow, idl::InsertFlowPubSubType>(pl::kInsertFlow, pl::kStatsReader);
  for (const Status& st : {t.status(), ack.status(), pw.status(), s.status(), hb.status(), f.status()})
    if (!st) return Error{st.message()};
  std::optional<control::BatchCatch> catching;
  if (c.lqr_catch) {
    auto b = control::BatchCatch::create(eo, c.num_envs, c.catch_options, c.catch_targets);
    if (!b) return Error{b.message()};
    catching.emplace(std::move(*b));
  }
  // Names this process's batches (never 0: that is an unsequenced sender).
  const std::uint64_t epoch =
      (static_cast<std::uint64_t>(bus::monotonic_ns()) ^ (static_cast<std::uint64_t>(::getpid()) << 40)) | 1;
  DeliveryOptions dopt;
  dopt.max_unacked = c.max_unacked;
  dopt.resend_after_s = c.resend_after_s;
  Delivery delivery(c.name(), epoch, dopt, std::move(*t), std::move(*ack));
  auto impl = std::make_unique<Impl>(c, std::move(*p), std::move(delivery), std::move(*pw), std::move(*s), std::move(*hb),
                                     std::move(*f), std::move(*e), std::move(*agent));
  impl->catching = std::move(catching);
  if (auto st = impl->load_state(); !st) return Error{"cannot resume the counters: " + st.message()};
  return std::unique_ptr<SimWorker>(new SimWorker(std::move(impl)));
}

SimWorker::SimWorker(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
SimWorker::~SimWorker() = default;

Result<WorkerSummary> SimWorker::run() {
  Impl& m = *impl_;
  const WorkerConfig& c = m.cfg;
  const int N = m.env.size(), O = m.env.obs_size(), A = env::BatchEnv::kActionSize;
  std::vector<float> obs(static_cast<std::size_t>(N) * O), actions(static_cast<std::size_t>(N) * A), applied(actions.size());
  env::StepOutput out;
  const double step_s = c.env.dt * c.env.substeps;
  const auto record_limit = static_cast<std::size_t>(std::ceil(c.cvode_seconds / step_s));
  m.stopping = &stop_;
  m.publish_stats(0, m.steps, false);
  while (!stop_.load() && (c.max_steps == 0 || m.steps < static_cast<std::uint64_t>(c.max_steps))) {
    m.tick();
    // Without a buffer the transitions would be lost: wait for one (also while it restarts).
    if (m.delivery.matched() == 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      continue;
    }
    std::copy_n(m.env.observations(), obs.size(), obs.data());
    if (m.version == 0) {
      for (auto& a : actions) a = static_cast<float>(m.explore.uniform(-1, 1));
    } else {
      m.agent.act(obs.data(), N, actions.data(), false, m.explore);
    }
    if (m.catching)
      m.catching->apply(m.env, actions.data(), applied.data());
    else
      applied = actions;
    for (int i = 0; i < N; ++i) {
      auto& r = m.rec[static_cast<std::size_t>(i)];
      if (r.on) r.input.push_back({step_s * static_cast<double>(r.input.size()), c.env.u_max * std::clamp(applied[i * A], -1.0f, 1.0f)});
    }
    m.env.step(applied.data(), out);
    bool episode_ended = false;
    auto& p = m.pending;
    for (int i = 0; i < N; ++i) {
      auto& r = m.rec[static_cast<std::size_t>(i)];
      if (m.catching && out.done(i)) m.catching->episode_ended(i);  // a new episode
      if (out.end[i] == env::EndReason::kNonFinite) {  // counted by the environment
        r.on = false;
        m.maybe_record(i);
        continue;
      }
      p.obs().insert(p.obs().end(), obs.begin() + i * O, obs.begin() + (i + 1) * O);
      p.act().insert(p.act().end(), actions.begin() + i * A, actions.begin() + (i + 1) * A);
      p.reward().push_back(out.reward[i]);
      p.next_obs().insert(p.next_obs().end(), out.next_obs.begin() + i * O, out.next_obs.begin() + (i + 1) * O);
      p.terminal().push_back(out.terminal(i) ? 1 : 0);
      if (r.on && r.input.size() >= record_limit) m.finish_recording(i);
      if (out.done(i)) {
        episode_ended = true;
        ++m.episodes;
        m.returns.push_back(out.episode_return[i]);
        if (static_cast<int>(m.returns.size()) > kReturnWindow) m.returns.pop_front();
        m.finish_recording(i);
        m.maybe_record(i);
      }
      if (static_cast<int>(p.reward().size()) >= c.publish_batch) m.flush(stop_);
    }
    m.steps += static_cast<std::uint64_t>(N);
    if (episode_ended && m.assembler.version() > m.version) {
      m.flush(stop_);  // a batch never mixes versions
      m.apply_policy();
    }
  }
  m.flush(stop_);
  (void)m.delivery.drain(c.ack_wait_s, [&m] { m.tick_stats(); });
  m.publish_stats(seconds_since(m.last_stats), m.steps_mark, true);
  return WorkerSummary{m.steps, m.episodes, m.version, m.delivery.counts()};
}

}  // namespace rdip::sim_worker
