#include "cyclone/dds.h"

namespace rdip::cyclone {

std::string error_text(dds_return_t rc) { return dds_strretcode(rc); }

Entity& Entity::operator=(Entity&& o) noexcept {
  if (this != &o) {
    if (h_ > 0) dds_delete(h_);
    h_ = o.h_;
    o.h_ = 0;
  }
  return *this;
}

Entity::~Entity() {
  if (h_ > 0) dds_delete(h_);
}

Result<Participant> Participant::create(int domain) {
  if (domain < 0 || domain > 232) return Error{"domain " + std::to_string(domain) + " out of range 0..232"};
  const dds_entity_t h = dds_create_participant(static_cast<dds_domainid_t>(domain), nullptr, nullptr);
  if (h < 0) return Error{"cannot create a participant in domain " + std::to_string(domain) + ": " + error_text(h)};
  return Participant(h);
}

Result<Topic> Topic::create(const Participant& p, const dds_topic_descriptor_t* type,
                            const std::string& name) {
  const dds_entity_t h = dds_create_topic(p.handle(), type, name.c_str(), nullptr, nullptr);
  if (h < 0) return Error{"cannot create topic '" + name + "': " + error_text(h)};
  return Topic(h, name);
}

namespace detail {

Result<dds_entity_t> create_endpoint(bool writer, const Participant& p, const Topic& t,
                                     const QosSpec& q) {
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos,
                       q.reliability == QosSpec::Reliability::kReliable ? DDS_RELIABILITY_RELIABLE
                                                                         : DDS_RELIABILITY_BEST_EFFORT,
                       DDS_MSECS(100));
  dds_qset_durability(qos, q.durability == QosSpec::Durability::kTransientLocal
                               ? DDS_DURABILITY_TRANSIENT_LOCAL
                               : DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, q.history_depth);
  if (q.deadline) dds_qset_deadline(qos, static_cast<dds_duration_t>(q.deadline->count()));
  const dds_entity_t h = writer ? dds_create_writer(p.handle(), t.handle(), qos, nullptr)
                                : dds_create_reader(p.handle(), t.handle(), qos, nullptr);
  dds_delete_qos(qos);
  if (h < 0)
    return Error{std::string("cannot create a ") + (writer ? "writer" : "reader") + " on '" +
                 t.name() + "': " + error_text(h)};
  return h;
}

}  // namespace detail

Result<GuardCondition> GuardCondition::create(const Participant& p) {
  const dds_entity_t h = dds_create_guardcondition(p.handle());
  if (h < 0) return Error{"cannot create a guard condition: " + error_text(h)};
  return GuardCondition(h);
}

Result<WaitSet> WaitSet::create(const Participant& p) {
  const dds_entity_t h = dds_create_waitset(p.handle());
  if (h < 0) return Error{"cannot create a waitset: " + error_text(h)};
  return WaitSet(h);
}

Status WaitSet::attach_reader(dds_entity_t reader) {
  dds_set_status_mask(reader, DDS_DATA_AVAILABLE_STATUS);
  const dds_return_t rc = dds_waitset_attach(e_.handle(), reader, reader);
  if (rc < 0) return Error{"cannot attach a reader to the waitset: " + error_text(rc)};
  return Status::Ok();
}

Status WaitSet::attach(const GuardCondition& g) {
  const dds_return_t rc = dds_waitset_attach(e_.handle(), g.handle(), g.handle());
  if (rc < 0) return Error{"cannot attach a guard condition: " + error_text(rc)};
  return Status::Ok();
}

int WaitSet::wait(std::chrono::nanoseconds timeout) {
  return dds_waitset_wait(e_.handle(), nullptr, 0, static_cast<dds_duration_t>(timeout.count()));
}

}  // namespace rdip::cyclone
