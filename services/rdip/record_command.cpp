#include "record_command.h"

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cli/cli.h"
#include "core/format.h"
#include "core/stop_signal.h"
#include "cyclone/rt_topics.h"
#include "cli/security_options.h"
#include "sysid/excitation.h"
#include "sysid/recording.h"

namespace rdip::cli {

namespace {

using namespace std::chrono_literals;
using Clock = std::chrono::steady_clock;

constexpr const char* kWho = "rdip record";
constexpr double kBridgeTripSpeed = 25.0;  // hardware_bridge's default --max-arm-speed [rad/s]
constexpr double kStopTimeout = 5.0;       // [s] DEADLINE after the program: the ramp to rest
constexpr double kActivateRetry = 0.5;     // [s] between ACTIVATE requests while not ACTIVE
constexpr double kLongInterval = 1.5e-3;   // [s] a row interval above this skipped a rig sample
constexpr unsigned long long kCommandsBeforeActivate = 20;  // u = 0 Commands (about 20 ms)

struct RecordArgs {
  std::string out;
  std::string excite;           // excitation spec; empty: record only (another controller drives)
  double duration = 0;          // [s] record-only length of rig time
  int domain = 60;
  std::string topic_prefix = "rdip/rt";
  std::string rig = "rig0";
  double wait_s = 5;            // [s] for the first State, for ACTIVE, and for a State stream that stops
  std::string note;
  bool activate = true;         // with --excite: send ACTIVATE before and DEACTIVATE after
  double max_arm_speed = 20;    // [rad/s] refuse programs that ask for more
  bool force = false;           // write over an existing --out
  SecurityOptions security;     // DDS-Security (docs/security.md): --security, --identity

  std::vector<std::string> validate(bool duration_given) const {
    std::vector<std::string> p;
    if (out.empty()) p.push_back("--out must name the recording file");
    if (!out.empty() && !force && std::filesystem::exists(out))
      p.push_back("--out '" + out + "' exists (a recording cannot be made again): give another, or --force");
    if (excite.empty() && !(duration > 0 && duration <= 86400))
      p.push_back("--duration must be in (0, 86400] s when recording without --excite");
    if (!excite.empty() && duration_given)
      p.push_back("--duration: with --excite the program sets the length (its lead, duration, rest, repeats)");
    if (domain < 0 || domain > 232) p.push_back("--domain must be 0..232, got " + std::to_string(domain));
    if (topic_prefix.empty()) p.push_back("--topic-prefix must not be empty");
    if (rig.empty() || rig.size() > 32) p.push_back("--rig must be 1..32 characters");
    if (!(wait_s > 0 && wait_s <= 3600)) p.push_back("--wait must be in (0, 3600] s, got " + format_number(wait_s));
    if (!(max_arm_speed > 0 && max_arm_speed < kBridgeTripSpeed))
      p.push_back("--max-arm-speed must be in (0, " + format_number(kBridgeTripSpeed) +
                  ") rad/s (below the bridge's trip), got " + format_number(max_arm_speed));
    return p;
  }
};

// What a finished (or stopped) recording was like.
struct RecordSummary {
  std::uint64_t rows = 0;
  double duration = 0;             // [s] rig time from the first row to the last
  std::uint64_t missed = 0;        // State samples lost on the way (gaps in State.seq)
  std::uint64_t repeats = 0;       // States that carried no new telemetry (same rig stamp): no row
  std::uint64_t long_intervals = 0;  // row intervals over kLongInterval: rig samples the bridge skipped
  double longest_interval = 0;     // [s]
  bool interrupted = false;        // stopped by SIGINT/SIGTERM
};

// The end of a run: the exit status and, when not kOk, the one-line reason.
struct Outcome {
  int exit_code = kOk;
  std::string error;
};

const char* lifecycle_name(rdip_rt_LifecycleState s) {
  switch (s) {
    case rdip_rt_LIFECYCLE_INACTIVE: return "INACTIVE";
    case rdip_rt_LIFECYCLE_ACTIVE: return "ACTIVE";
    case rdip_rt_LIFECYCLE_STOPPING: return "STOPPING";
    case rdip_rt_LIFECYCLE_FAULT: return "FAULT";
    case rdip_rt_LIFECYCLE_ESTOP: return "ESTOP";
  }
  return "?";
}

double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// One recording run: a DDS client of the bridge that writes every State it receives as a row.
// Single-threaded; stop() only sets a flag (async-signal-safe), seen within one wait (20 ms).
class Recorder {
 public:
  Recorder(const RecordArgs& a, std::optional<sysid::Excitation> e, sysid::CsvRecordingWriter w)
      : a_(a), e_(e), player_(e ? std::optional<sysid::ExcitationPlayer>(*e) : std::nullopt), writer_(std::move(w)), names_{a.topic_prefix}, batch_(2000) {}
  Recorder(const Recorder&) = delete;
  Recorder& operator=(const Recorder&) = delete;
  ~Recorder() { deactivate(); }

  Status init() {
    auto p = cyclone::Participant::create(a_.domain, a_.security.files());
    if (!p) return p.status();
    dp_.emplace(std::move(*p));
    auto ts = cyclone::Topic::create(*dp_, &rdip_rt_State_desc, names_.state());
    if (!ts) return ts.status();
    ts_.emplace(std::move(*ts));
    auto tc = cyclone::Topic::create(*dp_, &rdip_rt_Command_desc, names_.command());
    if (!tc) return tc.status();
    tc_.emplace(std::move(*tc));
    auto tl = cyclone::Topic::create(*dp_, &rdip_rt_LifecycleRequest_desc, names_.lifecycle());
    if (!tl) return tl.status();
    tl_.emplace(std::move(*tl));
    auto rs = cyclone::Reader<rdip_rt_State>::create(*dp_, *ts_, cyclone::qos::state_all(50ms));
    if (!rs) return rs.status();
    states_.emplace(std::move(*rs));
    auto rc = cyclone::Reader<rdip_rt_Command>::create(*dp_, *tc_, cyclone::qos::command(std::nullopt));
    if (!rc) return rc.status();
    commands_.emplace(std::move(*rc));
    if (e_) {
      // Offered 20 ms: within the bridge's requested Command DEADLINE (we write every 1 ms).
      auto wc = cyclone::Writer<rdip_rt_Command>::create(*dp_, *tc_, cyclone::qos::command(20ms));
      if (!wc) return wc.status();
      command_.emplace(std::move(*wc));
      auto wl = cyclone::Writer<rdip_rt_LifecycleRequest>::create(*dp_, *tl_, cyclone::qos::event());
      if (!wl) return wl.status();
      lifecycle_.emplace(std::move(*wl));
    }
    auto ws = cyclone::WaitSet::create(*dp_);
    if (!ws) return ws.status();
    ws_.emplace(std::move(*ws));
    return ws_->attach_reader(states_->handle());
  }

  void stop() { stop_.store(true, std::memory_order_relaxed); }

  Outcome run() {
    enum class Phase { kFirstState, kActivating, kProgram, kStopping, kRecording, kDone };
    Phase phase = Phase::kFirstState;
    const Clock::time_point started = Clock::now();
    Clock::time_point last_state_at = started, phase_at = started, requested_at = started;
    std::int64_t first_stamp = 0, last_stamp = 0, program_t0 = 0;
    std::uint64_t last_seq = 0;
    bool have_state = false;
    rdip_rt_LifecycleState lifecycle = rdip_rt_LIFECYCLE_INACTIVE;
    double u_cmd = 0;
    const double program_length = e_ ? sysid::excitation_duration(*e_) : 0.0;
    rdip_rt_Command seen{};
    rdip_rt_Command cmd{};
    cyclone::set_string(cmd.rig, a_.rig);
    auto fail = [&](std::string why) { return Outcome{kRunFailed, std::move(why)}; };

    while (phase != Phase::kDone) {
      if (stop_.load(std::memory_order_relaxed)) {
        s_.interrupted = true;
        break;
      }
      ws_->wait(20ms);
      // Record only: u_cmd is the latest Command another controller sent (as of this wake-up).
      while (commands_->take_one(seen))
        if (!e_ && a_.rig == seen.rig) u_cmd = seen.u;
      const int n = states_->take_many(batch_.data(), static_cast<int>(batch_.size()));
      const Clock::time_point now = Clock::now();
      for (int i = 0; i < n && phase != Phase::kDone; ++i) {
        const rdip_rt_State& st = batch_[static_cast<std::size_t>(i)];
        if (a_.rig != st.rig) continue;
        last_state_at = now;
        lifecycle = st.lifecycle;
        if (!have_state) {
          have_state = true;
          first_stamp = last_stamp = st.rig_stamp_ns;
          phase = e_ ? Phase::kActivating : Phase::kRecording;
          phase_at = now;
        } else {
          if (st.seq <= last_seq)
            return fail("the bridge restarted (State seq went from " + std::to_string(last_seq) + " back to " +
                        std::to_string(st.seq) + ")");
          s_.missed += st.seq - last_seq - 1;
          if (st.rig_stamp_ns < last_stamp) return fail("the rig's clock went back (was the rig restarted?)");
        }
        last_seq = st.seq;
        // The bridge publishes every loop; a loop without new telemetry repeats the last sample.
        const bool fresh = s_.rows == 0 || st.rig_stamp_ns > last_stamp;
        // In whole microseconds, as the file writes it (sysid::write_csv: %.6f), so that a row the
        // file shows at t = duration is never written (rows cover [0, duration)).
        const double t = 1e-6 * static_cast<double>((st.rig_stamp_ns - first_stamp + 500) / 1000);
        bool program_ended = false;

        switch (phase) {
          case Phase::kActivating:
            if (st.lifecycle == rdip_rt_LIFECYCLE_ACTIVE && (requested_ || !a_.activate)) {
              phase = Phase::kProgram;
              phase_at = now;
              program_t0 = st.rig_stamp_ns;
              if (commands_->matched_writers() > 1)
                std::fprintf(stderr, "%s: warning: another Command writer is on %s: it may fight the excitation\n",
                             kWho, names_.command().c_str());
            } else if (st.lifecycle == rdip_rt_LIFECYCLE_FAULT || st.lifecycle == rdip_rt_LIFECYCLE_ESTOP) {
              return fail(std::string("the bridge is in ") + lifecycle_name(st.lifecycle) +
                          " (flags " + std::to_string(st.flags) + "): reset it or release the E-stop first");
            }
            break;
          case Phase::kProgram:
            if (st.lifecycle != rdip_rt_LIFECYCLE_ACTIVE)
              return fail("the bridge left ACTIVE " + format_number(1e-9 * static_cast<double>(st.rig_stamp_ns - program_t0), 4) +
                          " s into the program (now " + lifecycle_name(st.lifecycle) + ", flags " +
                          std::to_string(st.flags) + ")");
            if (1e-9 * static_cast<double>(st.rig_stamp_ns - program_t0) >= program_length) {
              program_ended = true;
              phase_at = now;
              if (a_.activate) {
                request(rdip_rt_TRANSITION_DEACTIVATE);
                phase = Phase::kStopping;
              } else {
                phase = Phase::kDone;
              }
            }
            break;
          case Phase::kStopping:
            // Until a new sample at rest (INACTIVE) or the bridge's own stop (FAULT, ESTOP): the last row.
            if (fresh && st.lifecycle != rdip_rt_LIFECYCLE_ACTIVE && st.lifecycle != rdip_rt_LIFECYCLE_STOPPING)
              phase = Phase::kDone;
            break;
          case Phase::kRecording:
            if (t >= a_.duration) {
              phase = Phase::kDone;
              continue;  // rows cover [0, duration)
            }
            break;
          default: break;
        }
        // The excitation: one Command per State, u = 0 until ACTIVE, the program's u(t) from the
        // first ACTIVE State (the arm braked into each rest: ExcitationPlayer), u = 0 once more
        // at its end.
        if (e_ && (phase == Phase::kActivating || phase == Phase::kProgram || program_ended)) {
          u_cmd = phase == Phase::kProgram
                      ? player_->command(1e-9 * static_cast<double>(st.rig_stamp_ns - program_t0), st.dtheta)
                      : 0.0;
          cmd.seq = ++command_seq_;
          // steady_clock is CLOCK_MONOTONIC, the bridge's clock for its latency statistics.
          cmd.stamp_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
          cmd.state_stamp_ns = st.stamp_ns;
          cmd.u = u_cmd;
          command_->write(cmd);
        } else if (e_) {
          u_cmd = 0;
        }
        if (!fresh) {
          ++s_.repeats;
          continue;
        }
        if (s_.rows > 0) {
          const double dt = 1e-9 * static_cast<double>(st.rig_stamp_ns - last_stamp);
          if (dt > kLongInterval) ++s_.long_intervals;
          if (dt > s_.longest_interval) s_.longest_interval = dt;
        }
        last_stamp = st.rig_stamp_ns;
        sysid::Sample row{t, st.seq, st.theta, st.alpha, st.beta, st.dtheta, st.dalpha, st.dbeta, u_cmd, st.u, st.flags};
        if (auto w = writer_.append(row); !w) return Outcome{kOutputFailed, w.message()};
        s_.rows = writer_.rows();
        s_.duration = t;
      }

      // Requests and time limits (wall clock: the rig's clock stops with its stream). ACTIVATE
      // only after some u = 0 Commands, so that the bridge never sees ACTIVE without a fresh one
      // (which it would count as a stale-command event).
      if (phase == Phase::kActivating && a_.activate && command_seq_ >= kCommandsBeforeActivate &&
          (!requested_ || (seconds_since(requested_at) > kActivateRetry && lifecycle != rdip_rt_LIFECYCLE_ACTIVE)) &&
          lifecycle_->matched_readers() > 0 && command_->matched_readers() > 0) {
        request(rdip_rt_TRANSITION_ACTIVATE);
        requested_at = Clock::now();
      }
      if (!have_state && seconds_since(started) > a_.wait_s)
        return fail("no State from the bridge on domain " + std::to_string(a_.domain) + " topic " + names_.state() +
                    " for rig " + a_.rig + " within " + format_number(a_.wait_s) + " s");
      if (have_state && seconds_since(last_state_at) > a_.wait_s)
        return fail("State stopped arriving (none for " + format_number(a_.wait_s) + " s after t = " +
                    format_number(s_.duration, 6) + " s)");
      if (phase == Phase::kActivating && seconds_since(phase_at) > a_.wait_s)
        return fail(std::string("the bridge did not become ACTIVE within ") + format_number(a_.wait_s) + " s (" +
                    lifecycle_name(lifecycle) + (a_.activate ? ")" : "; --no-activate: activate it yourself)"));
      if (phase == Phase::kStopping && seconds_since(phase_at) > kStopTimeout) {
        std::fprintf(stderr, "%s: warning: the bridge did not come to rest within %g s of DEACTIVATE (%s)\n", kWho,
                     kStopTimeout, lifecycle_name(lifecycle));
        phase = Phase::kDone;
      }
    }
    deactivate();
    if (auto f = writer_.finish(); !f) return Outcome{kOutputFailed, f.message()};
    return {};
  }

  const RecordSummary& summary() const { return s_; }

 private:
  void request(rdip_rt_LifecycleTransition t) {
    rdip_rt_LifecycleRequest r{};
    cyclone::set_string(r.rig, a_.rig);
    r.seq = ++request_seq_;
    r.transition = t;
    lifecycle_->write(r);
    if (t == rdip_rt_TRANSITION_ACTIVATE) requested_ = true;
    if (t == rdip_rt_TRANSITION_DEACTIVATE) requested_ = false;
  }
  // On every way out after an ACTIVATE: leave the bridge ramping the arm to rest.
  void deactivate() {
    if (requested_ && lifecycle_) request(rdip_rt_TRANSITION_DEACTIVATE);
  }

  RecordArgs a_;
  std::optional<sysid::Excitation> e_;
  std::optional<sysid::ExcitationPlayer> player_;  // e_'s program, braking the arm into each rest
  sysid::CsvRecordingWriter writer_;
  cyclone::RtTopicNames names_;
  std::vector<rdip_rt_State> batch_;  // take_many storage, allocated once
  std::atomic<bool> stop_{false};
  bool requested_ = false;  // ACTIVATE sent and not yet answered by DEACTIVATE
  unsigned long long command_seq_ = 0, request_seq_ = 0;
  RecordSummary s_;
  std::optional<cyclone::Participant> dp_;
  std::optional<cyclone::Topic> ts_, tc_, tl_;
  std::optional<cyclone::Reader<rdip_rt_State>> states_;
  std::optional<cyclone::Reader<rdip_rt_Command>> commands_;
  std::optional<cyclone::Writer<rdip_rt_Command>> command_;
  std::optional<cyclone::Writer<rdip_rt_LifecycleRequest>> lifecycle_;
  std::optional<cyclone::WaitSet> ws_;
};

using RecorderSignals = StopOnSignal<Recorder>;

int run_record(const RecordArgs& a, bool duration_given) {
  RecorderSignals::install();
  if (auto p = a.validate(duration_given); !p.empty()) {
    report_error(kWho, join_problems(p));
    return kBadInput;
  }
  std::optional<sysid::Excitation> e;
  if (!a.excite.empty()) {
    auto parsed = sysid::parse_excitation(a.excite);
    if (!parsed) {
      report_error(kWho, "--excite '" + a.excite + "': " + parsed.message());
      return kBadInput;
    }
    const double peak = sysid::excitation_peak_speed(*parsed);
    if (peak > a.max_arm_speed) {
      report_error(kWho, "--excite '" + a.excite + "' asks for an arm speed of " + format_number(peak, 4) +
                             " rad/s, above --max-arm-speed " + format_number(a.max_arm_speed) +
                             " rad/s (lower the amplitude, pulse or repeats)");
      return kBadInput;
    }
    e = *parsed;
  }
  sysid::Recording header;
  header.rig = a.rig;
  header.excitation = e ? sysid::to_string(*e) : "none";
  header.note = a.note;
  auto writer = sysid::CsvRecordingWriter::open(a.out, header);
  if (!writer) {
    report_error(kWho, "--out '" + a.out + "': " + writer.message());
    return kOutputFailed;
  }
  Recorder recorder(a, e, std::move(*writer));
  if (auto st = recorder.init(); !st) {
    report_error(kWho, st.message());
    return kRunFailed;
  }
  RecorderSignals::attach(&recorder);
  const Outcome o = recorder.run();
  RecorderSignals::detach();
  if (o.exit_code != kOk) {
    report_error(kWho, o.error + (o.exit_code == kRunFailed ? " (nothing written to " + a.out + ")" : ""));
    return o.exit_code;
  }
  const RecordSummary& s = recorder.summary();
  std::printf("%s: %llu rows, %.3f s, %llu samples missed (seq gaps), %llu repeated States, %llu intervals over "
              "%.1f ms (longest %.1f ms)%s -> %s\n",
              kWho, static_cast<unsigned long long>(s.rows), s.duration, static_cast<unsigned long long>(s.missed),
              static_cast<unsigned long long>(s.repeats), static_cast<unsigned long long>(s.long_intervals),
              kLongInterval * 1e3, s.longest_interval * 1e3, s.interrupted ? ", stopped early" : "", a.out.c_str());
  return kOk;
}

}  // namespace

void add_record_command(CLI::App& app, int& exit_code) {
  auto a = std::make_shared<RecordArgs>();
  CLI::App* c = app.add_subcommand("record", "Record the bridge's State stream to a recording file (docs/sysid.md); "
                                              "with --excite, drive an excitation program");
  c->footer(
      "Every new rig sample of the State stream (1 kHz) becomes a row: t,seq,theta,alpha,beta,dtheta,dalpha,dbeta,u_cmd,u,flags.\n"
      "--excite SPEC, e.g. 'free-swing amplitude=8 pulse=0.1 rest=4 repeats=3', 'sine frequency=1 duration=2 "
      "rest=3', 'none duration=10' (docs/sysid.md, \"Excitation\").\n"
      "Exit status: 0 recorded (also when stopped by Ctrl-C); 1 the file could not be written; 2 bad input; "
      "3 the run failed (no State, the bridge refused or left ACTIVE): nothing is written then.");
  c->add_option("--out", a->out, "Recording file (CSV), written whole at the end")->required();
  c->add_option("--excite", a->excite, "Excitation program to drive (ACTIVATE, a Command per State, DEACTIVATE)");
  CLI::Option* duration = c->add_option("--duration", a->duration, "Without --excite: seconds of rig time to record");
  c->add_option("--domain", a->domain, "DDS domain")->capture_default_str();
  c->add_option("--topic-prefix", a->topic_prefix, "DDS topic prefix")->capture_default_str();
  c->add_option("--rig", a->rig, "Rig name (DDS key)")->capture_default_str();
  c->add_option("--wait", a->wait_s, "Seconds to wait for the first State (and for ACTIVE)")->capture_default_str();
  c->add_option("--note", a->note, "Free text for the file's header");
  CLI::Option* no_activate =
      c->add_flag("!--no-activate", a->activate, "With --excite: do not send ACTIVATE/DEACTIVATE (start when ACTIVE)");
  CLI::Option* max_speed =
      c->add_option("--max-arm-speed", a->max_arm_speed, "With --excite: refuse programs faster than this [rad/s]")
          ->capture_default_str();
  c->add_flag("--force", a->force, "Write over an existing --out");
  a->security.add_to(*c, "recorder");
  c->callback([a, duration, no_activate, max_speed, &exit_code] {
    for (const CLI::Option* o : {no_activate, max_speed})
      if (a->excite.empty() && o->count() > 0) {
        report_error(kWho, o->get_name() + " takes effect only with --excite");
        exit_code = kBadInput;
        return;
      }
    std::string bad = a->security.problem(false);
    if (Status st = a->security.check(); bad.empty() && !st) bad = st.message();
    if (!bad.empty()) {
      report_error(kWho, bad);
      exit_code = kBadInput;
      return;
    }
    exit_code = run_record(*a, duration->count() > 0);
  });
}

}  // namespace rdip::cli
