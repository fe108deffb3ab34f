#include "monitor.h"

#include <chrono>
#include <cmath>
#include <cstdio>

#include "bus/plane.h"
#include "fastdds/healthPubSubTypes.h"
#include "fastdds/trainPubSubTypes.h"

namespace rdip::cli {

namespace {

// The CSV's columns: every field any report has, in this order.
const std::vector<std::string> kColumns = {
    "steps", "episodes", "mean_return", "policy_version", "latest_version", "steps_per_s", "nonfinite_resets",
    "cvode_checks", "cvode_max_angle_error", "cvode_max_rate_error", "cvode_exceeded", "cvode_reference_error",
    "cvode_unjudged", "updates", "updates_per_s",
    "critic_loss", "actor_loss", "alpha", "q_mean", "entropy", "batches_received", "size", "capacity", "inserted",
    "rejected_nonfinite", "rejected_range", "sampled", "refused_requests", "inserts_per_s", "samples_per_insert",
    "insert_blocked", "sample_blocked", "snapshots", "last_snapshot_s", "prioritized", "priorities_applied",
    "priorities_stale", "priority_updates_refused"};

Report from(const idl::LearnerMetrics& m) {
  return {"learner", m.learner().to_string(),
          {{"updates", static_cast<double>(m.updates())}, {"policy_version", m.policy_version()},
           {"updates_per_s", m.updates_per_s()}, {"critic_loss", m.critic_loss()}, {"actor_loss", m.actor_loss()},
           {"alpha", m.alpha()}, {"q_mean", m.q_mean()}, {"entropy", m.entropy()},
           {"batches_received", static_cast<double>(m.batches_received())}, {"size", static_cast<double>(m.buffer_size())}}};
}

Report from(const idl::BufferStats& s) {
  return {"buffer", s.buffer().to_string(),
          {{"size", static_cast<double>(s.size())}, {"capacity", static_cast<double>(s.capacity())},
           {"inserted", static_cast<double>(s.inserted())}, {"rejected_nonfinite", static_cast<double>(s.rejected_nonfinite())},
           {"rejected_range", static_cast<double>(s.rejected_range())}, {"sampled", static_cast<double>(s.sampled())},
           {"refused_requests", static_cast<double>(s.refused_requests())}, {"inserts_per_s", s.inserts_per_s()},
           {"samples_per_insert", s.samples_per_insert()}, {"insert_blocked", static_cast<double>(s.insert_blocked())},
           {"sample_blocked", static_cast<double>(s.sample_blocked())}, {"snapshots", static_cast<double>(s.snapshots())},
           {"last_snapshot_s", s.last_snapshot_s()}, {"prioritized", s.prioritized() ? 1.0 : 0.0},
           {"priorities_applied", static_cast<double>(s.priorities_applied())},
           {"priorities_stale", static_cast<double>(s.priorities_stale())},
           {"priority_updates_refused", static_cast<double>(s.priority_updates_refused())}}};
}

Report from(const idl::WorkerStats& w) {
  return {"worker", w.worker().to_string(),
          {{"steps", static_cast<double>(w.steps())}, {"episodes", static_cast<double>(w.episodes())},
           {"mean_return", w.mean_return()}, {"policy_version", w.policy_version()}, {"latest_version", w.latest_version()},
           {"steps_per_s", w.steps_per_s()}, {"nonfinite_resets", static_cast<double>(w.nonfinite_resets())},
           {"cvode_checks", static_cast<double>(w.cvode_checks())}, {"cvode_max_angle_error", w.cvode_max_angle_error()},
           {"cvode_max_rate_error", w.cvode_max_rate_error()}, {"cvode_exceeded", static_cast<double>(w.cvode_exceeded())},
           {"cvode_reference_error", w.cvode_reference_error()},
           {"cvode_unjudged", static_cast<double>(w.cvode_unjudged())}}};
}

std::string number(double v) {
  char buf[64];
  if (std::isfinite(v) && v == std::floor(v) && std::abs(v) < 1e15)
    std::snprintf(buf, sizeof buf, "%.0f", v);
  else
    std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

}  // namespace

double Report::get(const std::string& name, double fallback) const {
  for (const auto& [k, v] : fields)
    if (k == name) return v;
  return fallback;
}

struct PlaneMonitor::Impl {
  bus::Participant participant;
  bus::Reader<idl::LearnerMetrics> learner;
  bus::Reader<idl::BufferStats> buffer;
  bus::Reader<idl::WorkerStats> worker;
  bus::Reader<idl::Heartbeat> health;
  bus::WaitSet ws;
  std::map<std::string, Report> learners, buffers, workers;
  std::uint64_t heartbeats = 0;
};

Result<std::unique_ptr<PlaneMonitor>> PlaneMonitor::create(const bus::BusOptions& o) {
  auto p = bus::Participant::create(o);
  if (!p) return Error{p.message()};
  namespace pl = bus::plane;
  auto l = p->reader<idl::LearnerMetrics, idl::LearnerMetricsPubSubType>(pl::kLearnerMetrics, pl::kStatsReader);
  auto b = p->reader<idl::BufferStats, idl::BufferStatsPubSubType>(pl::kBufferStats, pl::kStatsReader);
  auto w = p->reader<idl::WorkerStats, idl::WorkerStatsPubSubType>(pl::kWorkerStats, pl::kStatsReader);
  auto h = p->reader<idl::Heartbeat, idl::HeartbeatPubSubType>(pl::kHealth, pl::kStatsReader);
  for (const Status& s : {l.status(), b.status(), w.status(), h.status()})
    if (!s) return Error{s.message()};
  auto impl = std::unique_ptr<Impl>(new Impl{std::move(*p), std::move(*l), std::move(*b), std::move(*w), std::move(*h), {}, {}, {}, {}, 0});
  impl->ws.attach(impl->learner);
  impl->ws.attach(impl->buffer);
  impl->ws.attach(impl->worker);
  impl->ws.attach(impl->health);
  return std::unique_ptr<PlaneMonitor>(new PlaneMonitor(std::move(impl)));
}

PlaneMonitor::PlaneMonitor(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
PlaneMonitor::~PlaneMonitor() = default;

void PlaneMonitor::poll(int wait_ms) {
  Impl& m = *impl_;
  m.ws.wait(std::chrono::milliseconds(wait_ms));
  idl::LearnerMetrics lm;
  while (m.learner.take(lm)) m.learners[lm.learner().to_string()] = from(lm);
  idl::BufferStats bs;
  while (m.buffer.take(bs)) m.buffers[bs.buffer().to_string()] = from(bs);
  idl::WorkerStats wst;
  while (m.worker.take(wst)) m.workers[wst.worker().to_string()] = from(wst);
  idl::Heartbeat hb;
  while (m.health.take(hb)) ++m.heartbeats;
}

std::vector<Report> PlaneMonitor::reports() const {
  std::vector<Report> r;
  for (const auto* group : {&impl_->learners, &impl_->buffers, &impl_->workers})
    for (const auto& [k, v] : *group) r.push_back(v);
  return r;
}

bool PlaneMonitor::has(const std::string& kind) const {
  if (kind == "learner") return !impl_->learners.empty();
  if (kind == "buffer") return !impl_->buffers.empty();
  if (kind == "worker") return !impl_->workers.empty();
  return false;
}

std::uint64_t PlaneMonitor::heartbeats() const { return impl_->heartbeats; }

std::string PlaneMonitor::view(const std::vector<Report>& reports) {
  std::string s;
  for (const auto& r : reports) {
    s += r.kind + " " + r.key;
    for (const auto& [k, v] : r.fields) s += " " + k + "=" + number(v);
    s += "\n";
  }
  return s;
}

std::string PlaneMonitor::csv_header() {
  std::string s = "t_s,kind,key";
  for (const auto& c : kColumns) s += "," + c;
  return s;
}

std::string PlaneMonitor::csv_rows(double t, const std::vector<Report>& reports) {
  std::string s;
  for (const auto& r : reports) {
    s += number(t) + "," + r.kind + "," + r.key;
    for (const auto& c : kColumns) {
      s += ",";
      for (const auto& [k, v] : r.fields)
        if (k == c) s += number(v);
    }
    s += "\n";
  }
  return s;
}

}  // namespace rdip::cli
