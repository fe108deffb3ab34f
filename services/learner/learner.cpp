#include "learner.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "bus/heartbeat.h"
#include "bus/plane.h"
#include "bus/policy_chunks.h"
#include "core/binary_io.h"
#include "core/format.h"
#include "fastdds/healthPubSubTypes.h"
#include "fastdds/trainPubSubTypes.h"
#include "policy/policy.h"
#include "tqc/agent.h"
#include "tqc/export.h"

namespace rdip::learner {

namespace fs = std::filesystem;

namespace {
using clock = std::chrono::steady_clock;
double seconds_since(clock::time_point t) { return std::chrono::duration<double>(clock::now() - t).count(); }
constexpr std::uint32_t kStateVersion = 1;
}  // namespace

std::vector<std::string> LearnerConfig::validate() const {
  std::vector<std::string> p = bus.validate();
  for (auto& s : tqc.validate()) p.push_back("tqc: " + s);
  if (update_threads < 1 || update_threads > 64)
    p.push_back("update_threads must be in [1, 64], got " + std::to_string(update_threads));
  if (tqc.obs_size > static_cast<int>(idl::kMaxObsSize) || tqc.act_size > static_cast<int>(idl::kMaxActSize))
    p.push_back("obs_size and act_size must be at most " + std::to_string(idl::kMaxObsSize) + " and " +
                std::to_string(idl::kMaxActSize));
  if (tqc.batch_size > static_cast<int>(idl::kMaxSampleBatch) ||
      tqc.batch_size * std::max(tqc.obs_size, 1) > 16384)
    p.push_back("batch_size must be at most " + std::to_string(idl::kMaxSampleBatch) +
                " and batch_size x obs_size at most 16384 (the SampleBatch bound), got " + std::to_string(tqc.batch_size));
  if (run_dir.empty()) p.push_back("run_dir must be given");
  if (publish_every < 1) p.push_back("publish_every must be >= 1");
  if (prefetch < 1 || prefetch > 32) p.push_back("prefetch must be in [1, 32] (the sample_batch history)");
  if (!(checkpoint_every_s > 0)) p.push_back("checkpoint_every_s must be > 0");
  if (!(metrics_every_s > 0)) p.push_back("metrics_every_s must be > 0");
  if (!(request_timeout_s > 0)) p.push_back("request_timeout_s must be > 0");
  if (total_steps < 0 || max_updates < 0) p.push_back("total_steps and max_updates must be >= 0");
  if (candidate_every < 0) p.push_back("candidate_every must be >= 0, got " + std::to_string(candidate_every));
  if (name.empty() || name.size() > 63) p.push_back("name must have 1 to 63 characters");
  // They go into the exported policy, which a non-positive one would make unusable.
  if (!(rate_scale > 0 && std::isfinite(rate_scale))) p.push_back("rate_scale must be > 0, got " + format_number(rate_scale));
  if (!(u_max > 0 && std::isfinite(u_max))) p.push_back("u_max must be > 0, got " + format_number(u_max));
  return p;
}

struct Learner::Impl {
  LearnerConfig cfg;
  bus::Participant participant;
  bus::Writer<idl::SampleRequest> requests;
  bus::Reader<idl::SampleBatch> batches;
  bus::Writer<idl::PriorityUpdate> priorities;
  bus::Writer<idl::PolicyWeights> policy;
  bus::Writer<idl::LearnerMetrics> metrics_writer;
  bus::Writer<idl::Heartbeat> health;
  tqc::Agent agent;
  std::uint32_t version = 0;
  std::uint64_t request_seq = 0, heartbeats = 0, received = 0, refused = 0, inserted = 0, buffer_size = 0;
  long long last_candidate = -1;  // the multiple of candidate_every last written (or found written)
  int outstanding = 0;
  double wall_before = 0;
  tqc::UpdateStats st;
  idl::PriorityUpdate priority_update;  // its sequences keep their capacity between batches
  std::uint64_t priority_seq = 0;

  Impl(const LearnerConfig& c, bus::Participant p, bus::Writer<idl::SampleRequest> rq, bus::Reader<idl::SampleBatch> b,
       bus::Writer<idl::PriorityUpdate> pu, bus::Writer<idl::PolicyWeights> pw, bus::Writer<idl::LearnerMetrics> m,
       bus::Writer<idl::Heartbeat> h, tqc::Agent a)
      : cfg(c), participant(std::move(p)), requests(std::move(rq)), batches(std::move(b)), priorities(std::move(pu)),
        policy(std::move(pw)), metrics_writer(std::move(m)), health(std::move(h)), agent(std::move(a)) {
    priority_update.learner(cfg.name);
  }

  // One update on a SampleBatch; a prioritized one (ids and weights) is weighted and its TD
  // errors are sent back. A lost PriorityUpdate only leaves those priorities older.
  Status learn(idl::SampleBatch& sb) {
    const bool prioritized = !sb.ids().empty();
    const tqc::BatchView view{static_cast<int>(sb.size()), sb.obs().data(), sb.act().data(), sb.reward().data(),
                              sb.next_obs().data(), sb.terminal().data(), prioritized ? sb.weights().data() : nullptr};
    auto& td = priority_update.td_errors();
    td.resize(prioritized ? sb.size() : 0);
    if (auto s = agent.update(view, &st, prioritized ? td.data() : nullptr); !s) return s;
    if (prioritized) {
      priority_update.seq(++priority_seq);
      priority_update.epoch(sb.epoch());
      priority_update.ids().swap(sb.ids());
      (void)priorities.write(priority_update);
      priority_update.ids().swap(sb.ids());
    }
    return Status::Ok();
  }

  std::string path(const std::string& name) const { return (fs::path(cfg.run_dir) / name).string(); }

  void credit(std::uint32_t n, bool reset) {
    idl::SampleRequest q;
    q.learner(cfg.name);
    q.seq(++request_seq);
    q.batch_size(static_cast<std::uint32_t>(cfg.tqc.batch_size));
    q.credits(n);
    q.reset(reset);
    if (requests.write(q)) outstanding = reset ? static_cast<int>(n) : outstanding + static_cast<int>(n);
  }

  void publish_policy() {
    ++version;
    const auto& actor = agent.actor();
    std::vector<std::uint32_t> dims;
    for (auto d : actor.shape().dims()) dims.push_back(static_cast<std::uint32_t>(d));
    const auto params = actor.params();
    for (const auto& chunk : bus::split_policy(params.data(), static_cast<std::size_t>(params.size()), dims, version,
                                               static_cast<std::uint64_t>(agent.updates())))
      (void)policy.write(chunk);
  }

  Status checkpoint(double wall) {
    BinaryWriter w;
    w.put(kStateVersion);
    w.put<std::int64_t>(agent.updates());
    w.put(version);
    w.put(received);
    w.put(inserted);
    w.put(wall);
    // The pair replaces the last one whole (tqc::save_checkpoint_pair): a crash keeps a pair.
    if (auto s = tqc::save_checkpoint_pair(agent, path("agent.ckpt"), path("learner.state"), w.bytes()); !s) return s;
    if (!cfg.run_options.empty())
      if (auto s = save_run_options(path("learner.args"), cfg.run_options); !s) return s;
    return exported().save(path("policy.rdpol"));
  }

  policy::Policy exported() const {
    policy::PolicyInfo info;
    info.ep_encoding = cfg.ep_one_hot ? policy::EpEncoding::kOneHot : policy::EpEncoding::kScalar;
    info.rate_scale = cfg.rate_scale;
    info.u_max = cfg.u_max;
    char notes[160];
    std::snprintf(notes, sizeof notes, "rdip training plane: %lld updates, policy version %u",
                  static_cast<long long>(agent.updates()), version);
    info.notes = notes;
    return tqc::export_policy(agent, info);
  }

  // The candidate of the last multiple of candidate_every that `inserted` reached, unless it
  // was written before (LearnerConfig::candidate_every).
  Status write_candidate() {
    if (cfg.candidate_every <= 0 || inserted < static_cast<std::uint64_t>(cfg.candidate_every)) return {};
    const auto at = static_cast<long long>(inserted / static_cast<std::uint64_t>(cfg.candidate_every)) * cfg.candidate_every;
    if (at == last_candidate) return {};
    last_candidate = at;
    char name[64];
    std::snprintf(name, sizeof name, "candidates/candidate-%011lld.rdpol", at);
    std::error_code ec;
    if (fs::exists(path(name), ec)) return {};
    fs::create_directories(path("candidates"), ec);
    if (ec) return Error{"cannot create " + path("candidates") + ": " + ec.message()};
    const std::string tmp = path(name) + ".tmp";
    if (auto s = exported().save(tmp); !s) return s;
    fs::rename(tmp, path(name), ec);
    if (ec) return Error{"cannot write " + path(name) + ": " + ec.message()};
    return {};
  }

  Status load_state() {
    const std::string file = path("learner.state");
    auto bytes = read_file(file);
    if (!bytes) return Error{bytes.message()};
    BinaryReader r(std::move(*bytes), file);
    std::uint32_t v = 0;
    std::int64_t updates = 0;
    Status s = r.get(v);
    if (s && v != kStateVersion) return Error{file + ": format version " + std::to_string(v) + ", this build reads 1"};
    if (s) s = r.get(updates);
    if (s && updates != agent.updates())
      return Error{file + " belongs with " + std::to_string(updates) + " updates but agent.ckpt has " +
                   std::to_string(agent.updates()) + " (interrupted checkpoint?)"};
    if (s) s = r.get(version);
    if (s) s = r.get(received);
    if (s) s = r.get(inserted);
    if (s) s = r.get(wall_before);
    return s;
  }

  void publish_metrics(double interval_s, std::int64_t updates_before, bool stopping) {
    idl::LearnerMetrics m;
    m.learner(cfg.name);
    m.stamp_ns(bus::monotonic_ns());
    m.updates(static_cast<std::uint64_t>(agent.updates()));
    m.policy_version(version);
    m.updates_per_s(static_cast<double>(agent.updates() - updates_before) / std::max(1e-9, interval_s));
    m.critic_loss(st.critic_loss), m.actor_loss(st.actor_loss), m.alpha(st.alpha), m.alpha_loss(st.alpha_loss);
    m.q_mean(st.q_mean), m.entropy(st.entropy);
    m.buffer_size(buffer_size);
    m.buffer_capacity(0);
    m.batches_received(received);
    m.batches_refused(refused);
    (void)metrics_writer.write(m);
    (void)health.write(bus::next_heartbeat(cfg.name, "learner", heartbeats, m.stamp_ns(), stopping));
  }
};

Result<std::unique_ptr<Learner>> Learner::create(const LearnerConfig& c) {
  if (auto p = c.validate(); !p.empty()) return Error{"learner config: " + join_problems(p)};
  const fs::path ckpt = fs::path(c.run_dir) / "agent.ckpt";
  if (!c.resume && fs::exists(ckpt))
    return Error{"run directory '" + c.run_dir + "' already holds a learner checkpoint: resume it or choose another"};
  for (const char* name : {"learner.state", "learner.args", "policy.rdpol"})  // a run's files without its checkpoint
    if (!c.resume && fs::exists(fs::path(c.run_dir) / name))
      return Error{"run directory '" + c.run_dir + "' holds " + name + " (a run's file): choose another or remove it"};
  if (c.resume && !fs::exists(ckpt)) return Error{"nothing to resume in '" + c.run_dir + "' (no agent.ckpt)"};
  if (c.resume && !c.run_options.empty()) {
    const std::string args = (fs::path(c.run_dir) / "learner.args").string();
    if (auto saved = load_run_options(args))
      if (auto d = run_options_difference(*saved, c.run_options, args, c.may_change); !d.empty()) return Error{d};
  }
  std::error_code ec;  // made only once the run is known to start (a refused resume leaves nothing)
  fs::create_directories(c.run_dir, ec);
  if (ec) return Error{"cannot create run directory '" + c.run_dir + "': " + ec.message()};
  auto agent = tqc::Agent::create(c.tqc);
  if (!agent) return Error{agent.message()};
  agent->set_threads(c.update_threads);
  bus::BusOptions bo = c.bus;
  bo.name = c.name;
  auto p = bus::Participant::create(bo);
  if (!p) return Error{p.message()};
  namespace pl = bus::plane;
  auto rq = p->writer<idl::SampleRequest, idl::SampleRequestPubSubType>(pl::kSampleRequest, pl::kSampleRequestWriter);
  auto b = p->reader<idl::SampleBatch, idl::SampleBatchPubSubType>(pl::kSampleBatch, pl::kSampleBatchReader);
  auto pu = p->writer<idl::PriorityUpdate, idl::PriorityUpdatePubSubType>(pl::kPriorityUpdate, pl::kPriorityUpdateWriter);
  auto pw = p->writer<idl::PolicyWeights, idl::PolicyWeightsPubSubType>(pl::kPolicy, pl::kPolicyWriter);
  auto m = p->writer<idl::LearnerMetrics, idl::LearnerMetricsPubSubType>(pl::kLearnerMetrics, pl::kStatsWriter);
  auto h = p->writer<idl::Heartbeat, idl::HeartbeatPubSubType>(pl::kHealth, pl::kStatsWriter);
  for (const Status& st : {rq.status(), b.status(), pu.status(), pw.status(), m.status(), h.status()})
    if (!st) return Error{st.message()};
  auto impl = std::make_unique<Impl>(c, std::move(*p), std::move(*rq), std::move(*b), std::move(*pu), std::move(*pw),
                                     std::move(*m), std::move(*h), std::move(*agent));
  if (c.resume) {
    if (auto s = tqc::recover_checkpoint_pair(ckpt.string(), impl->path("learner.state")); !s) return Error{s.message()};
    if (auto s = impl->agent.load_checkpoint(ckpt.string()); !s) return Error{s.message()};
    if (auto s = impl->load_state(); !s) return Error{"cannot resume: " + s.message()};
  }
  return std::unique_ptr<Learner>(new Learner(std::move(impl)));
}

Learner::Learner(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Learner::~Learner() = default;

Result<LearnerSummary> Learner::run() {
  Impl& m = *impl_;
  const LearnerConfig& c = m.cfg;
  const auto t0 = clock::now();
  auto last_metrics = clock::now(), last_checkpoint = clock::now(), last_batch = clock::now();
  std::int64_t updates_mark = m.agent.updates();
  // A resumed learner republishes its weights at once (workers may have restarted).
  if (c.resume && m.agent.updates() > 0) {
    if (m.version > 0) --m.version;  // the same version number again (1 if none was published)
    m.publish_policy();
  }
  // The buffer may not have matched our request writer yet: the first credits are repeated
  // (reset) until batches flow.
  m.credit(static_cast<std::uint32_t>(c.prefetch), true);
  idl::SampleBatch sb;
  bool done = false;
  m.publish_metrics(0, updates_mark, false);
  // An error from the plane (not from an update) keeps the updates made since the last
  // checkpoint: the agent is sound, so it is checkpointed before the run ends.
  auto fail_after_checkpoint = [&](const std::string& what) -> Error {
    if (auto s = m.checkpoint(m.wall_before + seconds_since(t0)); !s) return Error{what + " (checkpoint: " + s.message() + ")"};
    return Error{what + " (checkpointed at " + std::to_string(m.agent.updates()) + " updates)"};
  };
  while (!stop_.load() && !done) {
    if (m.batches.wait(std::chrono::milliseconds(20)) && m.batches.take(sb)) {
      if (sb.status() == idl::SAMPLE_REFUSED) {
        ++m.refused;
        m.publish_metrics(seconds_since(last_metrics), updates_mark, true);
        return fail_after_checkpoint("the buffer refused our sample request: " + sb.reason().to_string());
      }
      --m.outstanding;
      ++m.received;
      last_batch = clock::now();
      m.inserted = sb.inserted();
      m.buffer_size = sb.buffer_size();
      const bool shaped = static_cast<int>(sb.size()) == c.tqc.batch_size && sb.obs_size() == c.tqc.obs_size &&
                          sb.act_size() == c.tqc.act_size &&
                          sb.obs().size() == static_cast<std::size_t>(c.tqc.obs_size) * sb.size() &&
                          sb.next_obs().size() == sb.obs().size() &&
                          sb.act().size() == static_cast<std::size_t>(c.tqc.act_size) * sb.size() &&
                          sb.reward().size() == sb.size() && sb.terminal().size() == sb.size() &&
                          sb.weights().size() == sb.ids().size() && (sb.ids().empty() || sb.ids().size() == sb.size());
      if (!shaped)
        return fail_after_checkpoint(
            "a SampleBatch of " + std::to_string(sb.size()) + " transitions of obs_size " + std::to_string(sb.obs_size()) +
            " and act_size " + std::to_string(sb.act_size()) + " does not match this learner's --batch " +
            std::to_string(c.tqc.batch_size) + ", observation size " + std::to_string(c.tqc.obs_size) +
            " (--ep-encoding) and action size " + std::to_string(c.tqc.act_size));
      if (auto s = m.learn(sb); !s) return Error{s.message()};
      if (m.agent.updates() % c.publish_every == 0) m.publish_policy();
      if (auto s = m.write_candidate(); !s) return fail_after_checkpoint("candidate: " + s.message());
      if (m.outstanding <= c.prefetch / 2) m.credit(static_cast<std::uint32_t>(c.prefetch - m.outstanding), false);
      done = (c.total_steps > 0 && m.inserted >= static_cast<std::uint64_t>(c.total_steps)) ||
             (c.max_updates > 0 && m.agent.updates() >= c.max_updates);
    } else if (seconds_since(last_batch) >= c.request_timeout_s) {
      m.credit(static_cast<std::uint32_t>(c.prefetch), true);
      last_batch = clock::now();
    }
    if (seconds_since(last_metrics) >= c.metrics_every_s) {
      m.publish_metrics(seconds_since(last_metrics), updates_mark, false);
      updates_mark = m.agent.updates(), last_metrics = clock::now();
    }
    if (seconds_since(last_checkpoint) >= c.checkpoint_every_s) {
      if (auto s = m.checkpoint(m.wall_before + seconds_since(t0)); !s) return Error{"checkpoint: " + s.message()};
      last_checkpoint = clock::now();
    }
  }
  m.credit(0, true);  // withdraw our credit
  if (m.agent.updates() % c.publish_every != 0) m.publish_policy();
  m.publish_metrics(seconds_since(last_metrics), updates_mark, true);
  if (auto s = m.checkpoint(m.wall_before + seconds_since(t0)); !s) return Error{"checkpoint: " + s.message()};
  LearnerSummary sum;
  sum.updates = m.agent.updates();
  sum.policy_version = m.version;
  sum.inserted = m.inserted;
  sum.done = done;
  return sum;
}

}  // namespace rdip::learner
