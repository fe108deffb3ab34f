#include "cyclone/dds.h"

#include <dds/security/dds_security_api_defs.h>

#include <ctime>
#include <filesystem>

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

namespace {

#ifdef RDIP_CYCLONE_SECURITY_DIR
// The participant QoS properties of Cyclone 0.10's builtin plugins (dds_security_api_defs.h):
// each library by its path, and each file as a "file:" URI.
dds_qos_t* security_qos(const security::SecurityFiles& f) {
  dds_qos_t* q = dds_create_qos();
  const auto lib = [](const char* name) { return std::string(RDIP_CYCLONE_SECURITY_DIR "/lib") + name + ".so"; };
  dds_qset_prop(q, DDS_SEC_PROP_AUTH_LIBRARY_PATH, lib("dds_security_auth").c_str());
  dds_qset_prop(q, DDS_SEC_PROP_AUTH_LIBRARY_INIT, "init_authentication");
  dds_qset_prop(q, DDS_SEC_PROP_AUTH_LIBRARY_FINALIZE, "finalize_authentication");
  dds_qset_prop(q, DDS_SEC_PROP_CRYPTO_LIBRARY_PATH, lib("dds_security_crypto").c_str());
  dds_qset_prop(q, DDS_SEC_PROP_CRYPTO_LIBRARY_INIT, "init_crypto");
  dds_qset_prop(q, DDS_SEC_PROP_CRYPTO_LIBRARY_FINALIZE, "finalize_crypto");
  dds_qset_prop(q, DDS_SEC_PROP_ACCESS_LIBRARY_PATH, lib("dds_security_ac").c_str());
  dds_qset_prop(q, DDS_SEC_PROP_ACCESS_LIBRARY_INIT, "init_access_control");
  dds_qset_prop(q, DDS_SEC_PROP_ACCESS_LIBRARY_FINALIZE, "finalize_access_control");
  const auto uri = [](const std::string& path) { return "file:" + std::filesystem::absolute(path).string(); };
  dds_qset_prop(q, DDS_SEC_PROP_AUTH_IDENTITY_CA, uri(f.identity_ca).c_str());
  dds_qset_prop(q, DDS_SEC_PROP_AUTH_IDENTITY_CERT, uri(f.certificate).c_str());
  dds_qset_prop(q, DDS_SEC_PROP_AUTH_PRIV_KEY, uri(f.private_key).c_str());
  dds_qset_prop(q, DDS_SEC_PROP_ACCESS_PERMISSIONS_CA, uri(f.permissions_ca).c_str());
  dds_qset_prop(q, DDS_SEC_PROP_ACCESS_GOVERNANCE, uri(f.governance).c_str());
  dds_qset_prop(q, DDS_SEC_PROP_ACCESS_PERMISSIONS, uri(f.permissions).c_str());
  return q;
}
#endif

}  // namespace

bool Participant::security_available() {
#ifdef RDIP_CYCLONE_SECURITY_DIR
  return true;
#else
  return false;
#endif
}

Result<Participant> Participant::make(int domain, const security::SecurityFiles* security, bool check) {
  if (domain < 0 || domain > 232) return Error{"domain " + std::to_string(domain) + " out of range 0..232"};
  dds_qos_t* qos = nullptr;
  if (security) {
#ifdef RDIP_CYCLONE_SECURITY_DIR
    if (Status st = check ? security->check(std::time(nullptr)) : Status::Ok(); !st) return Error{st.message()};
    qos = security_qos(*security);
#else
    (void)check;
    return Error{"this build of rdip found no Cyclone DDS security plugins (libdds_security_auth.so, libddsc0debian)"};
#endif
  }
  const dds_entity_t h = dds_create_participant(static_cast<dds_domainid_t>(domain), qos, nullptr);
  if (qos != nullptr) dds_delete_qos(qos);
  if (h < 0)
    return Error{std::string("cannot create a ") + (security ? "secure " : "") + "participant in domain " +
                 std::to_string(domain) + ": " + error_text(h)};
  return Participant(h);
}

Result<Participant> Participant::create(int domain, const std::optional<security::SecurityFiles>& security) {
  return make(domain, security ? &*security : nullptr, true);
}

Result<Participant> Participant::create_unchecked(int domain, const security::SecurityFiles& security) {
  return make(domain, &security, false);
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
                       static_cast<dds_duration_t>(q.max_blocking_time.count()));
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
