// Small RAII types over Cyclone DDS's C API (0.10.2 ships no C++ binding): every entity is
// deleted by its owner's destructor, creation returns Result<> (errors as values naming the
// entity and Cyclone's reason), and the samples are the idlc-generated C structs. The real-time
// topics use only bounded types, so take() copies into caller storage and never allocates.
// Thread-safety: Cyclone entities may be used from several threads; these wrappers add no state
// beyond the handle, so the same holds for them.
#pragma once

#include <dds/dds.h>

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>

#include "core/result.h"
#include "security/files.h"

namespace rdip::cyclone {

std::string error_text(dds_return_t rc);

// One owned dds_entity_t (deleted on destruction; children go with their parent).
class Entity {
 public:
  Entity() = default;
  explicit Entity(dds_entity_t h) : h_(h) {}
  Entity(Entity&& o) noexcept : h_(o.h_) { o.h_ = 0; }
  Entity& operator=(Entity&& o) noexcept;
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  ~Entity();
  dds_entity_t handle() const { return h_; }

 private:
  dds_entity_t h_ = 0;
};

// The QoS of one endpoint kind. Cyclone 0.10.2 has no XML QoS profile loader, so the named
// profiles live in one place instead: qos_profiles.h (STYLE.md's "all QoS in one file").
struct QosSpec {
  enum class Reliability { kBestEffort, kReliable } reliability = Reliability::kReliable;
  enum class Durability { kVolatile, kTransientLocal } durability = Durability::kVolatile;
  int history_depth = 1;                            // KEEP_LAST depth
  std::optional<std::chrono::nanoseconds> deadline;  // DEADLINE period, none when unset
  // RELIABILITY's max_blocking_time: how long a reliable writer's write may wait for a full
  // history to drain (Cyclone's default 100 ms) before it fails with DDS_RETCODE_TIMEOUT. The
  // real-time profiles set 0: a write from the 1 kHz loop fails at once instead of blocking it.
  std::chrono::nanoseconds max_blocking_time = std::chrono::milliseconds(100);
};

// What the writes of one writer cost, for a loop that must not block on them: how many, how
// many Cyclone refused (dds_write not DDS_RETCODE_OK, e.g. a timeout on a full history), how
// many took longer than `slow_after`, and the longest. Plain counters: one thread writes them.
struct WriteCounters {
  std::uint64_t writes = 0, failed = 0, slow = 0;
  std::int64_t max_ns = 0;
  // Runs `write` (returns whether the sample was accepted) on the monotonic clock and counts it.
  template <class F>
  bool time(F&& write, std::chrono::nanoseconds slow_after) {
    const auto t0 = std::chrono::steady_clock::now();
    const bool ok = write();
    const std::int64_t ns = std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now() - t0).count();
    ++writes;
    if (!ok) ++failed;
    if (ns > slow_after.count()) ++slow;
    if (ns > max_ns) max_ns = ns;
    return ok;
  }
};

class Participant {
 public:
  // Joins `domain` (configured by CYCLONEDDS_URI, e.g. deploy/cyclone/loopback.xml). With
  // `security`, as that identity through Cyclone's builtin DDS-Security plugins (PKI-DH
  // authentication, access control by the signed governance and permissions, AES-GCM): the files
  // are checked first (SecurityFiles::check), and the error names the first bad one. A secure
  // participant matches only participants the same CA authenticated; an endpoint its permissions
  // do not allow is refused at creation (DDS_RETCODE_NOT_ALLOWED_BY_SECURITY).
  static Result<Participant> create(int domain, const std::optional<security::SecurityFiles>& security = std::nullopt);
  // The same with Cyclone alone judging the files (no SecurityFiles::check; its reasons go to its
  // log on stderr): for the tests of what Cyclone itself refuses.
  static Result<Participant> create_unchecked(int domain, const security::SecurityFiles& security);
  // Whether this build found Cyclone's security plugins (libdds_security_auth.so, ...).
  static bool security_available();
  dds_entity_t handle() const { return e_.handle(); }

 private:
  explicit Participant(dds_entity_t h) : e_(h) {}
  static Result<Participant> make(int domain, const security::SecurityFiles* security, bool check);
  Entity e_;
};

class Topic {
 public:
  static Result<Topic> create(const Participant& p, const dds_topic_descriptor_t* type,
                              const std::string& name);
  dds_entity_t handle() const { return e_.handle(); }
  const std::string& name() const { return name_; }

 private:
  Topic(dds_entity_t h, std::string name) : e_(h), name_(std::move(name)) {}
  Entity e_;
  std::string name_;
};

namespace detail {
Result<dds_entity_t> create_endpoint(bool writer, const Participant& p, const Topic& t,
                                     const QosSpec& q);
}

// A typed writer of the idlc-generated struct T.
template <class T>
class Writer {
 public:
  static Result<Writer> create(const Participant& p, const Topic& t, const QosSpec& q) {
    auto h = detail::create_endpoint(true, p, t, q);
    if (!h) return Error{h.message()};
    return Writer(*h);
  }
  // False when Cyclone refused the sample (the reason is not kept: the real-time path counts).
  bool write(const T& sample) { return dds_write(e_.handle(), &sample) == DDS_RETCODE_OK; }
  // The same, timed and counted in `c` (slow: over `slow_after`).
  bool write(const T& sample, WriteCounters& c, std::chrono::nanoseconds slow_after) {
    return c.time([&] { return write(sample); }, slow_after);
  }
  // Total offered-deadline misses so far.
  std::uint64_t deadline_missed() const {
    dds_offered_deadline_missed_status_t s{};
    dds_get_offered_deadline_missed_status(e_.handle(), &s);
    return s.total_count;
  }
  int matched_readers() const {
    dds_publication_matched_status_t s{};
    dds_get_publication_matched_status(e_.handle(), &s);
    return static_cast<int>(s.current_count);
  }
  dds_entity_t handle() const { return e_.handle(); }

 private:
  explicit Writer(dds_entity_t h) : e_(h) {}
  Entity e_;
};

// A typed reader of the idlc-generated struct T (bounded types only: no allocation in take).
template <class T>
class Reader {
 public:
  static Result<Reader> create(const Participant& p, const Topic& t, const QosSpec& q) {
    auto h = detail::create_endpoint(false, p, t, q);
    if (!h) return Error{h.message()};
    return Reader(*h);
  }
  // Takes everything pending; keeps the newest valid sample in `out`. Returns how many valid
  // samples were taken (0: `out` untouched).
  int take_latest(T& out) {
    int n = 0;
    for (;;) {
      T sample;
      void* ptrs[1] = {&sample};
      dds_sample_info_t info;
      const dds_return_t r = dds_take(e_.handle(), ptrs, &info, 1, 1);
      if (r <= 0) break;
      if (info.valid_data) {
        out = sample;
        ++n;
      }
    }
    return n;
  }
  // Takes up to `max` pending valid samples in arrival order into out[0..max) (caller storage:
  // no allocation); returns how many. With a deep history (qos::state_all) a reader woken late
  // gets every sample it slept through, not just the newest.
  int take_many(T* out, int max) {
    constexpr int kChunk = 64;
    int n = 0;
    while (n < max) {
      const int want = max - n < kChunk ? max - n : kChunk;
      void* ptrs[kChunk];
      dds_sample_info_t info[kChunk];
      for (int i = 0; i < want; ++i) ptrs[i] = &out[n + i];
      const dds_return_t r = dds_take(e_.handle(), ptrs, info, static_cast<size_t>(want), static_cast<uint32_t>(want));
      if (r <= 0) break;
      int kept = n;  // compact away invalid samples (disposals, unregistrations)
      for (int i = 0; i < r; ++i)
        if (info[i].valid_data) {
          if (kept != n + i) out[kept] = out[n + i];
          ++kept;
        }
      n = kept;
      if (r < want) break;
    }
    return n;
  }
  // Takes one valid sample in arrival order; false when none is pending.
  bool take_one(T& out) {
    for (;;) {
      void* ptrs[1] = {&out};
      dds_sample_info_t info;
      if (dds_take(e_.handle(), ptrs, &info, 1, 1) <= 0) return false;
      if (info.valid_data) return true;
    }
  }
  std::uint64_t deadline_missed() const {
    dds_requested_deadline_missed_status_t s{};
    dds_get_requested_deadline_missed_status(e_.handle(), &s);
    return s.total_count;
  }
  int matched_writers() const {
    dds_subscription_matched_status_t s{};
    dds_get_subscription_matched_status(e_.handle(), &s);
    return static_cast<int>(s.current_count);
  }
  dds_entity_t handle() const { return e_.handle(); }

 private:
  explicit Reader(dds_entity_t h) : e_(h) {}
  Entity e_;
};

// A guard condition: set() from any thread (or a signal handler's watcher) wakes a WaitSet.
class GuardCondition {
 public:
  static Result<GuardCondition> create(const Participant& p);
  void set() { dds_set_guardcondition(e_.handle(), true); }
  bool triggered() const {
    bool t = false;
    dds_read_guardcondition(e_.handle(), &t);
    return t;
  }
  dds_entity_t handle() const { return e_.handle(); }

 private:
  explicit GuardCondition(dds_entity_t h) : e_(h) {}
  Entity e_;
};

// Waits for readers' data or guard conditions.
class WaitSet {
 public:
  static Result<WaitSet> create(const Participant& p);
  // Attaches a reader (woken on data available) or a guard condition.
  Status attach_reader(dds_entity_t reader);
  Status attach(const GuardCondition& g);
  // Number of triggered entities (0 on timeout, < 0 on error).
  int wait(std::chrono::nanoseconds timeout);

 private:
  explicit WaitSet(dds_entity_t h) : e_(h) {}
  Entity e_;
};

// Copies a NUL-terminated string into an idlc bounded char array, truncating.
template <std::size_t N>
void set_string(char (&dst)[N], const std::string& s) {
  const std::size_t n = s.size() < N - 1 ? s.size() : N - 1;
  for (std::size_t i = 0; i < n; ++i) dst[i] = s[i];
  dst[n] = '\0';
}

}  // namespace rdip::cyclone
