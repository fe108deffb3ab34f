// libs/bus: a thin layer over Fast DDS for the training plane (issue 4). A Participant joins a
// domain with a participant profile of the one QoS file (deploy/qos/rdip_fastdds_profiles.xml);
// typed writers and readers are made from writer and reader profiles of the same file, by name.
// The generated IDL types are the only Fast DDS code a service sees: this header forward-declares
// the vendor classes, so a library that links rdip::bus does not compile Fast DDS headers unless
// it includes generated code.
//
// Ownership: writers and readers share their participant's state; the participant is deleted
// (delete_contained_entities, delete_participant: nothing is left in /dev/shm) when the last of
// Participant, Writer and Reader objects that refer to it is destroyed.
// Errors: creation returns an Error value naming the profile, topic or file; write() and take()
// return values, never throw. Thread-safety: a Writer or Reader may be used from one thread at a
// time; different ones from different threads. WaitSet::wait from one thread; WaitSet::wake from any
// thread (not from a signal handler: it takes a lock).
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/result.h"

namespace eprosima::fastdds::dds {
class TopicDataType;
}

namespace rdip::bus {

struct BusOptions {
  int domain_id = 0;
  // The QoS profile file; empty: $RDIP_QOS_PROFILES, else deploy/qos/rdip_fastdds_profiles.xml of
  // the source tree this was built from.
  std::string profiles_file;
  std::string participant_profile = "rdip_participant";
  std::string name = "rdip";
  // "IP:PORT[;IP:PORT]" of Fast DDS discovery servers: the participant joins as their client
  // (ROS_DISCOVERY_SERVER semantics). Empty: the profile's discovery (multicast on one host).
  std::string discovery_server;
  // IPv4 addresses of other hosts of the plane, "10.0.0.5" (each participant id 0..63 of the
  // domain's discovery ports) or "10.0.0.5:7412" (one port): the participant announces itself to
  // them by unicast besides the profile's own discovery. For SIMPLE discovery where multicast does
  // not reach (another subnet, a cloud network), and so for a secured pool across hosts (no
  // discovery server with DDS-Security in Fast DDS 2.9).
  std::vector<std::string> peers;
  // DDS-Security (Fast DDS's builtin.PKI-DH, builtin.Access-Permissions, builtin.AES-GCM-GMAC;
  // docs/security.md): the folder `rdip security init` made and the role whose files in it the
  // participant joins as. Empty folder: no security (such a participant meets only its like).
  std::string security_dir;
  std::string identity;

  std::vector<std::string> validate() const;
  // The security files checked now (Participant::create does it too), for a service to refuse
  // to start before it writes anything: "security file DIR/ROLE/cert.pem: ...". Ok without security.
  Status check_security() const;
};

// One IPv4 address and a port in 1..65535, "10.0.0.5:11811" (BusOptions::discovery_server).
bool is_ipv4_port(const std::string& text);
// One IPv4 address, with or without a port in 1..65535 (BusOptions::peers).
bool is_ipv4_peer(const std::string& text);

// The participant properties (name, value) that turn on Fast DDS's builtin security plugins with
// ROLE's files in DIR, as Participant::create sets them (for a program's own Fast DDS participant).
std::vector<std::pair<std::string, std::string>> security_properties(const std::string& dir, const std::string& role);

// The QoS file used when BusOptions::profiles_file is empty.
std::string default_profiles_file();

struct ParticipantState;  // Fast DDS entities; defined in bus.cpp

class RawWriter {
 public:
  // Blocks at most the profile's max_blocking_time when a reliable history is full.
  Status write(const void* sample);
  int matched() const;  // readers matched now
  ~RawWriter();
  RawWriter(RawWriter&&) noexcept;
  RawWriter& operator=(RawWriter&&) noexcept;
  struct Impl;

 private:
  friend class Participant;
  friend class WaitSet;
  explicit RawWriter(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

class RawReader {
 public:
  // Takes the next valid sample into `sample` (a value of the reader's type); false when none.
  bool take(void* sample);
  // Waits up to `timeout` for unread data; true when some is there.
  bool wait(std::chrono::milliseconds timeout);
  int matched() const;  // writers matched now
  ~RawReader();
  RawReader(RawReader&&) noexcept;
  RawReader& operator=(RawReader&&) noexcept;
  struct Impl;

 private:
  friend class Participant;
  friend class WaitSet;
  explicit RawReader(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// A typed writer of the generated type T (PubSub is its generated TopicDataType).
template <class T>
class Writer {
 public:
  explicit Writer(RawWriter raw) : raw_(std::move(raw)) {}
  Status write(const T& sample) { return raw_.write(&sample); }
  int matched() const { return raw_.matched(); }

 private:
  RawWriter raw_;
};

template <class T>
class Reader {
 public:
  explicit Reader(RawReader raw) : raw_(std::move(raw)) {}
  bool take(T& sample) { return raw_.take(&sample); }
  bool wait(std::chrono::milliseconds timeout) { return raw_.wait(timeout); }
  int matched() const { return raw_.matched(); }
  RawReader& raw() { return raw_; }

 private:
  RawReader raw_;
};

// Waits on several readers at once (Fast DDS WaitSet on their data-available conditions) and on
// a guard condition that wake() triggers.
class WaitSet {
 public:
  WaitSet();
  ~WaitSet();
  WaitSet(const WaitSet&) = delete;
  WaitSet& operator=(const WaitSet&) = delete;
  void attach(RawReader& reader);
  template <class T>
  void attach(Reader<T>& reader) { attach(reader.raw()); }
  // True when a reader has data or wake() was called; false on timeout.
  bool wait(std::chrono::milliseconds timeout);
  void wake();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

class Participant {
 public:
  // Errors: invalid options, an unreadable profile file, an unknown participant profile; with
  // security, a bad security file ("security file DIR/worker/cert.pem: expired on ...", the
  // files checked before Fast DDS reads them) or a participant Fast DDS refused.
  static Result<Participant> create(const BusOptions& options);
  // Whether this build of Fast DDS has DDS-Security (HAVE_SECURITY).
  static bool security_available();
  ~Participant();
  Participant(Participant&&) noexcept;
  Participant& operator=(Participant&&) noexcept;

  // T is a generated type, PubSub its generated TopicDataType (e.g. idl::TransitionBatch,
  // idl::TransitionBatchPubSubType). Errors name the topic and the profile.
  template <class T, class PubSub>
  Result<Writer<T>> writer(const std::string& topic, const std::string& profile) {
    auto raw = raw_writer(std::make_unique<PubSub>(), topic, profile);
    if (!raw) return Error{raw.message()};
    return Writer<T>(std::move(*raw));
  }
  template <class T, class PubSub>
  Result<Reader<T>> reader(const std::string& topic, const std::string& profile) {
    auto raw = raw_reader(std::make_unique<PubSub>(), topic, profile);
    if (!raw) return Error{raw.message()};
    return Reader<T>(std::move(*raw));
  }

 private:
  explicit Participant(std::shared_ptr<ParticipantState> state);
  Result<RawWriter> raw_writer(std::unique_ptr<eprosima::fastdds::dds::TopicDataType> type,
                               const std::string& topic, const std::string& profile);
  Result<RawReader> raw_reader(std::unique_ptr<eprosima::fastdds::dds::TopicDataType> type,
                               const std::string& topic, const std::string& profile);
  std::shared_ptr<ParticipantState> state_;
};

// Monotonic clock in ns, the stamp of every metric and heartbeat.
std::int64_t monotonic_ns();

}  // namespace rdip::bus
