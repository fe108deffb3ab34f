#include "bus/bus.h"

#include <arpa/inet.h>

#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <time.h>

#include <ctime>

#include <fastdds/dds/core/condition/GuardCondition.hpp>
#include <fastdds/dds/core/condition/StatusCondition.hpp>
#include <fastdds/dds/core/condition/WaitSet.hpp>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastrtps/config.h>
#include <fastrtps/utils/IPLocator.h>

#include "security/files.h"

namespace rdip::bus {

namespace dds = eprosima::fastdds::dds;

bool is_ipv4_port(const std::string& text) {
  // One IPv4 address and a port in 1..65535 (Fast DDS takes anything else and runs without it).
  const auto colon = text.rfind(':');
  const std::string ip = colon == std::string::npos ? "" : text.substr(0, colon);
  const std::string port = colon == std::string::npos ? "" : text.substr(colon + 1);
  in_addr addr{};
  const bool port_ok = !port.empty() && port.size() <= 5 && port.find_first_not_of("0123456789") == std::string::npos &&
                       std::stoi(port) >= 1 && std::stoi(port) <= 65535;
  return !ip.empty() && ::inet_pton(AF_INET, ip.c_str(), &addr) == 1 && port_ok;
}

bool is_ipv4_peer(const std::string& text) {
  in_addr addr{};
  return is_ipv4_port(text) || ::inet_pton(AF_INET, text.c_str(), &addr) == 1;
}

std::vector<std::string> BusOptions::validate() const {
  std::vector<std::string> p;
  // Fast DDS's default port mapping (7400 + 250 * domain) leaves the port range above 232.
  if (domain_id < 0 || domain_id > 232) p.push_back("domain_id must be in [0, 232], got " + std::to_string(domain_id));
  if (participant_profile.empty()) p.push_back("participant_profile must be given");
  if (name.empty() || name.size() > 63) p.push_back("name must have 1 to 63 characters");
  const std::string file = profiles_file.empty() ? default_profiles_file() : profiles_file;
  if (!std::filesystem::is_regular_file(file)) p.push_back("QoS profile file '" + file + "' does not exist");
  if (!discovery_server.empty() && !is_ipv4_port(discovery_server))
    p.push_back("discovery_server must be IPV4:PORT (port 1..65535), got '" + discovery_server + "'");
  for (const std::string& peer : peers)
    if (!is_ipv4_peer(peer)) p.push_back("peers must be IPV4 or IPV4:PORT, got '" + peer + "'");
  if (!security_dir.empty() && identity.empty()) p.push_back("identity must be given with security_dir");
  // Measured (docs/security.md): secured clients of a Fast DDS 2.9 discovery server, insecure or
  // itself secured, never match one another; secure discovery servers came with Fast DDS 2.10.
  if (!security_dir.empty() && !discovery_server.empty())
    p.push_back("DDS-Security and a discovery server do not go together with Fast DDS 2.9 (secured clients never match "
                "through it): drop the discovery server and use the profile's own discovery (docs/security.md)");
  if (!security_dir.empty() && !std::filesystem::is_directory(security_dir))
    p.push_back("security folder '" + security_dir + "' does not exist");
  return p;
}

// Fast DDS 2.9's builtin security plugins (its "Security" documentation; DDS-Security 1.1
// §9.3-9.5), each file as a URI.
std::vector<std::pair<std::string, std::string>> security_properties(const std::string& dir, const std::string& role) {
  const auto f = security::SecurityFiles::in_folder(dir, role);
  // Fast DDS reads only "file://PATH" (PKIDH.cpp: "Unsupported URI format file:/..." otherwise).
  const auto uri = [](const std::string& path) { return "file://" + std::filesystem::absolute(path).string(); };
  return {{"dds.sec.auth.plugin", "builtin.PKI-DH"},
          {"dds.sec.auth.builtin.PKI-DH.identity_ca", uri(f.identity_ca)},
          {"dds.sec.auth.builtin.PKI-DH.identity_certificate", uri(f.certificate)},
          {"dds.sec.auth.builtin.PKI-DH.private_key", uri(f.private_key)},
          {"dds.sec.access.plugin", "builtin.Access-Permissions"},
          {"dds.sec.access.builtin.Access-Permissions.permissions_ca", uri(f.permissions_ca)},
          {"dds.sec.access.builtin.Access-Permissions.governance", uri(f.governance)},
          {"dds.sec.access.builtin.Access-Permissions.permissions", uri(f.permissions)},
          {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"}};
}

Status BusOptions::check_security() const {
  if (security_dir.empty()) return Status::Ok();
  return security::SecurityFiles::in_folder(security_dir, identity).check(std::time(nullptr));
}

std::string default_profiles_file() {
  if (const char* e = std::getenv("RDIP_QOS_PROFILES"); e && *e) return e;
  return RDIP_DEFAULT_QOS_FILE;
}

std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

struct ParticipantState {
  std::string identity;  // the DDS-Security role; empty: no security
  dds::DomainParticipant* participant = nullptr;
  dds::Publisher* publisher = nullptr;
  dds::Subscriber* subscriber = nullptr;
  std::mutex mutex;  // guards topics and entity creation/deletion
  std::map<std::string, dds::Topic*> topics;

  ~ParticipantState() {
    if (!participant) return;
    participant->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant);
  }

  // Why an endpoint could not be made.
  std::string refused() const {
    return identity.empty() ? " (unknown profile?)"
                            : " (unknown profile, or not allowed by the permissions of identity " + identity + ")";
  }

  Result<dds::Topic*> topic(std::unique_ptr<dds::TopicDataType> type, const std::string& name) {
    if (auto it = topics.find(name); it != topics.end()) return it->second;
    dds::TypeSupport ts(type.release());
    const std::string type_name = ts.get_type_name();
    // Registering a type name again is harmless (RETCODE_OK for the same type).
    if (ts.register_type(participant) != ReturnCode_t::RETCODE_OK)
      return Error{"cannot register type " + type_name};
    dds::Topic* t = participant->create_topic(name, type_name, dds::TOPIC_QOS_DEFAULT);
    if (!t) return Error{"cannot create topic '" + name + "' of type " + type_name};
    topics[name] = t;
    return t;
  }
};

struct RawWriter::Impl {
  std::shared_ptr<ParticipantState> state;
  dds::DataWriter* writer = nullptr;
  ~Impl() {
    if (!writer) return;
    std::lock_guard lock(state->mutex);
    state->publisher->delete_datawriter(writer);
  }
};

struct RawReader::Impl {
  std::shared_ptr<ParticipantState> state;
  dds::DataReader* reader = nullptr;
  ~Impl() {
    if (!reader) return;
    std::lock_guard lock(state->mutex);
    state->subscriber->delete_datareader(reader);
  }
};

RawWriter::RawWriter(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RawWriter::~RawWriter() = default;
RawWriter::RawWriter(RawWriter&&) noexcept = default;
RawWriter& RawWriter::operator=(RawWriter&&) noexcept = default;

Status RawWriter::write(const void* sample) {
  if (impl_->writer->write(const_cast<void*>(sample))) return Status::Ok();
  return Error{"write on '" + impl_->writer->get_topic()->get_name() + "' failed (history full or timed out)"};
}

int RawWriter::matched() const {
  dds::PublicationMatchedStatus s;
  impl_->writer->get_publication_matched_status(s);
  return s.current_count;
}

RawReader::RawReader(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RawReader::~RawReader() = default;
RawReader::RawReader(RawReader&&) noexcept = default;
RawReader& RawReader::operator=(RawReader&&) noexcept = default;

bool RawReader::take(void* sample) {
  dds::SampleInfo info;
  while (impl_->reader->take_next_sample(sample, &info) == ReturnCode_t::RETCODE_OK)
    if (info.valid_data) return true;  // skips disposal and unregistration notices
  return false;
}

bool RawReader::wait(std::chrono::milliseconds timeout) {
  const auto ms = timeout.count();
  return impl_->reader->wait_for_unread_message(
      eprosima::fastrtps::Duration_t(static_cast<std::int32_t>(ms / 1000), static_cast<std::uint32_t>((ms % 1000) * 1'000'000)));
}

int RawReader::matched() const {
  dds::SubscriptionMatchedStatus s;
  impl_->reader->get_subscription_matched_status(s);
  return s.current_count;
}

struct WaitSet::Impl {
  dds::WaitSet waitset;
  dds::GuardCondition guard;
};

WaitSet::WaitSet() : impl_(std::make_unique<Impl>()) { impl_->waitset.attach_condition(impl_->guard); }
WaitSet::~WaitSet() = default;

void WaitSet::attach(RawReader& reader) {
  dds::StatusCondition& c = reader.impl_->reader->get_statuscondition();
  c.set_enabled_statuses(dds::StatusMask::data_available());
  impl_->waitset.attach_condition(c);
}

bool WaitSet::wait(std::chrono::milliseconds timeout) {
  dds::ConditionSeq active;
  const auto ms = timeout.count();
  const auto rc = impl_->waitset.wait(
      active, eprosima::fastrtps::Duration_t(static_cast<std::int32_t>(ms / 1000), static_cast<std::uint32_t>((ms % 1000) * 1'000'000)));
  if (impl_->guard.get_trigger_value()) impl_->guard.set_trigger_value(false);
  return rc == ReturnCode_t::RETCODE_OK;
}

void WaitSet::wake() { impl_->guard.set_trigger_value(true); }

namespace {

Status load_profiles(const std::string& file) {
  static std::mutex m;
  static std::map<std::string, bool> loaded;
  std::lock_guard lock(m);
  if (loaded.count(file)) return Status::Ok();
  if (dds::DomainParticipantFactory::get_instance()->load_XML_profiles_file(file) != ReturnCode_t::RETCODE_OK)
    return Error{"cannot load QoS profiles from '" + file + "'"};
  loaded[file] = true;
  return Status::Ok();
}

}  // namespace

Participant::Participant(std::shared_ptr<ParticipantState> state) : state_(std::move(state)) {}
Participant::~Participant() = default;
Participant::Participant(Participant&&) noexcept = default;
Participant& Participant::operator=(Participant&&) noexcept = default;

bool Participant::security_available() {
#if HAVE_SECURITY
  return true;
#else
  return false;
#endif
}

namespace {

// The peers besides the profile's own discovery. Fast DDS replaces its default initial peers (the
// domain's discovery multicast locator) by any list given, so a profile without a list of its own
// gets that locator back, and this host's participants (127.0.0.1: a host without multicast
// still finds its own) come with the peers. Port 0: Fast DDS sends to the domain's discovery port
// of every participant id up to the transport's maxInitialPeersRange (deploy/qos: 64).
void add_peers(dds::DomainParticipantQos& qos, int domain, const std::vector<std::string>& peers) {
  namespace rtps = eprosima::fastrtps::rtps;
  auto& list = qos.wire_protocol().builtin.initialPeersList;
  const auto add = [&](const std::string& address, std::uint32_t port) {
    rtps::Locator_t at;
    rtps::IPLocator::setIPv4(at, address);
    at.port = port;
    list.push_back(at);
  };
  if (list.empty()) add("239.255.0.1", qos.wire_protocol().port.getMulticastPort(static_cast<std::uint32_t>(domain)));
  add("127.0.0.1", 0);
  for (const std::string& peer : peers) {
    const auto colon = peer.rfind(':');
    add(colon == std::string::npos ? peer : peer.substr(0, colon),
        colon == std::string::npos ? 0 : static_cast<std::uint32_t>(std::stoi(peer.substr(colon + 1))));
  }
}

}  // namespace

Result<Participant> Participant::create(const BusOptions& o) {
  if (auto p = o.validate(); !p.empty()) return Error{"bus: " + join_problems(p)};
  if (!o.security_dir.empty() && !security_available())
    return Error{"bus: this build of Fast DDS has no DDS-Security (HAVE_SECURITY is 0)"};
  // Fast DDS says only "cannot create participant" for any bad file; this names the file.
  if (Status st = o.check_security(); !st) return Error{st.message()};
  const std::string file = o.profiles_file.empty() ? default_profiles_file() : o.profiles_file;
  if (auto s = load_profiles(file); !s) return Error{"bus: " + s.message()};
  // Fast DDS turns a SIMPLE-discovery participant into a discovery-server client when this is
  // set (the documented ROS_DISCOVERY_SERVER mechanism); it is read at participant creation.
  if (!o.discovery_server.empty()) setenv("ROS_DISCOVERY_SERVER", o.discovery_server.c_str(), 1);
  auto* factory = dds::DomainParticipantFactory::get_instance();
  dds::DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(o.participant_profile, qos) != ReturnCode_t::RETCODE_OK)
    return Error{"bus: no participant profile '" + o.participant_profile + "' in '" + file + "'"};
  qos.name(o.name);
  if (!o.peers.empty()) add_peers(qos, o.domain_id, o.peers);
  if (!o.security_dir.empty())
    for (auto& [name, value] : security_properties(o.security_dir, o.identity)) qos.properties().properties().emplace_back(name, value);
  auto state = std::make_shared<ParticipantState>();
  state->identity = o.security_dir.empty() ? "" : o.identity;
  state->participant = factory->create_participant(static_cast<dds::DomainId_t>(o.domain_id), qos);
  if (!state->participant)
    return Error{"bus: cannot create a " + std::string(o.security_dir.empty() ? "" : "secure ") +
                 "participant with profile '" + o.participant_profile + "'" +
                 (o.security_dir.empty() ? "" : " as " + o.identity + " (Fast DDS's log above says why)")};
  state->publisher = state->participant->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
  state->subscriber = state->participant->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
  if (!state->publisher || !state->subscriber) return Error{"bus: cannot create publisher or subscriber"};
  return Participant(std::move(state));
}

Result<RawWriter> Participant::raw_writer(std::unique_ptr<dds::TopicDataType> type, const std::string& topic,
                                          const std::string& profile) {
  std::lock_guard lock(state_->mutex);
  auto t = state_->topic(std::move(type), topic);
  if (!t) return Error{"bus: " + t.message()};
  dds::DataWriter* w = state_->publisher->create_datawriter_with_profile(*t, profile);
  if (!w) return Error{"bus: cannot create a writer on '" + topic + "' with profile '" + profile + "'" + state_->refused()};
  auto impl = std::make_unique<RawWriter::Impl>();
  impl->state = state_;
  impl->writer = w;
  return RawWriter(std::move(impl));
}

Result<RawReader> Participant::raw_reader(std::unique_ptr<dds::TopicDataType> type, const std::string& topic,
                                          const std::string& profile) {
  std::lock_guard lock(state_->mutex);
  auto t = state_->topic(std::move(type), topic);
  if (!t) return Error{"bus: " + t.message()};
  dds::DataReader* r = state_->subscriber->create_datareader_with_profile(*t, profile);
  if (!r) return Error{"bus: cannot create a reader on '" + topic + "' with profile '" + profile + "'" + state_->refused()};
  auto impl = std::make_unique<RawReader::Impl>();
  impl->state = state_;
  impl->reader = r;
  return RawReader(std::move(impl));
}

}  // namespace rdip::bus
