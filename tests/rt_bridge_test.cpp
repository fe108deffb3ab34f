// The real-time plane end to end, with the real processes: virtual_rig and hardware_bridge over
// UDP on loopback, the test standing in for the controller over Cyclone DDS; the controller's
// policy mode on the State it reads. The whole chain through a scenario: rt_scenario_test.cpp.
// Domains 70..79, one per test (75, 78, 79 are rt_scenario_test's); UDP ports 6200..6299, one
// pair per test (below every DDS port).
// Every process joins with DDS-Security as its identity (rt_security_dir(), docs/security.md);
// the test's own participant is the recorder's identity (it commands and operates).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <regex>
#include <thread>

#include "cyclone/rt_topics.h"
#include "policy/observation.h"
#include "policy/policy.h"
#include "rig_protocol/packet.h"
#include "rig_protocol/udp.h"
#include "rt_process.h"
#include "rt_samples.h"
#include "test_util/refused.h"
#include "test_util/run_command.h"
#include "model/fast_trig.h"
#include "tqc/agent.h"
#include "tqc/export.h"

namespace rdip::test {
namespace {

using namespace std::chrono_literals;

// The bridge runs at 1 kHz: poll every 2 ms.
bool eventually(const std::function<bool()>& f, std::chrono::milliseconds limit) {
  return test::eventually(f, limit, 2ms);
}

// argv with `role`'s security options appended.
std::vector<std::string> as(std::vector<std::string> argv, const std::string& role) {
  for (auto& a : secure_as(role)) argv.push_back(a);
  return argv;
}

template <class T>
T must(Result<T> r) {
  if (!r) ADD_FAILURE() << r.message();
  return std::move(r).value();
}

// A rig and a bridge, and a DDS client that plays the controller and the operator.
class Rig {
 public:
  Rig(int domain, int port, std::vector<std::string> bridge_args = {}) : domain_(domain), port_(port) {
    use_loopback_cyclone();
    prefix_ = "rt_test/" + std::to_string(domain);
    const std::string key = make_link_key("rt_test_" + std::to_string(domain));
    rig_.emplace(as({RDIP_VIRTUAL_RIG, "--port", std::to_string(port), "--domain", std::to_string(domain),
                     "--topic-prefix", prefix_, "--link-key", key},
                    "rig"));
    std::vector<std::string> b{RDIP_BRIDGE, "--rig-port", std::to_string(port), "--port", std::to_string(port + 1),
                               "--domain", std::to_string(domain), "--topic-prefix", prefix_, "--no-realtime",
                               // a loaded test machine may stall the rig for tens of ms
                               "--link-timeout-ms", "500", "--link-key", key};
    b = as(b, "bridge");
    b.insert(b.end(), bridge_args.begin(), bridge_args.end());
    std::this_thread::sleep_for(100ms);
    bridge_.emplace(b);
    auto p = cyclone::Participant::create(domain, security::SecurityFiles::in_folder(rt_security_dir(), "recorder"));
    EXPECT_TRUE(p) << p.message();
    dp_.emplace(std::move(*p));
    const cyclone::RtTopicNames n{prefix_};
    auto topic = [&](const dds_topic_descriptor_t* d, const std::string& name) {
      auto t = cyclone::Topic::create(*dp_, d, name);
      EXPECT_TRUE(t) << t.message();
      return std::move(*t);
    };
    ts_.emplace(topic(&rdip_rt_State_desc, n.state()));
    tc_.emplace(topic(&rdip_rt_Command_desc, n.command()));
    tl_.emplace(topic(&rdip_rt_LifecycleRequest_desc, n.lifecycle()));
    te_.emplace(topic(&rdip_rt_EStop_desc, n.estop()));
    tr_.emplace(topic(&rdip_rt_EStop_desc, n.estop_release()));
    tstat_.emplace(topic(&rdip_rt_BridgeStats_desc, n.stats()));
    state_.emplace(must(cyclone::Reader<rdip_rt_State>::create(*dp_, *ts_, cyclone::qos::state(50ms))));
    command_.emplace(must(cyclone::Writer<rdip_rt_Command>::create(*dp_, *tc_, cyclone::qos::command(20ms))));
    lifecycle_.emplace(must(cyclone::Writer<rdip_rt_LifecycleRequest>::create(*dp_, *tl_, cyclone::qos::event())));
    estop_.emplace(must(cyclone::Writer<rdip_rt_EStop>::create(*dp_, *te_, cyclone::qos::latched())));
    release_.emplace(must(cyclone::Writer<rdip_rt_EStop>::create(*dp_, *tr_, cyclone::qos::event())));
    stats_.emplace(must(cyclone::Reader<rdip_rt_BridgeStats>::create(*dp_, *tstat_, cyclone::qos::stats())));
    EXPECT_TRUE(eventually([&] { return latest().has_value(); }, 5000ms)) << "no State from the bridge";
    EXPECT_TRUE(eventually([&] {
      return lifecycle_->matched_readers() > 0 && command_->matched_readers() > 0 && release_->matched_readers() > 0;
    }, 3000ms));
  }
  ~Rig() {
    dp_.reset();
    if (bridge_) bridge_->stop();
    if (rig_) rig_->stop();
  }

  std::optional<rdip_rt_State> latest() {
    rdip_rt_State s;
    if (state_->take_latest(s) > 0) last_ = s;
    return last_;
  }
  // Waits until the newest State satisfies `f`.
  bool until(const std::function<bool(const rdip_rt_State&)>& f, std::chrono::milliseconds limit,
             const std::function<void()>& each = {}) {
    return eventually([&] {
      if (each) each();
      auto s = latest();
      return s && f(*s);
    }, limit);
  }
  void request(rdip_rt_LifecycleTransition t) { lifecycle_->write(lifecycle_request(++seq_, t)); }
  // A press, or an operator's release.
  void estop(bool engaged) { (engaged ? estop_ : release_)->write(estop_sample(engaged)); }
  // A sample on the press topic whatever `engaged` says (a release there is to be ignored).
  void on_press_topic(bool engaged) { estop_->write(estop_sample(engaged)); }
  void command(double u) {
    rdip_rt_Command c = command_sample(++seq_, u);
    c.stamp_ns = c.state_stamp_ns = last_ ? last_->stamp_ns : 0;
    command_->write(c);
  }
  std::optional<rdip_rt_BridgeStats> stats() {
    rdip_rt_BridgeStats s;
    if (stats_->take_latest(s) > 0) last_stats_ = s;
    return last_stats_;
  }
  // Stops the bridge; its exit JSON.
  std::string stop_bridge() {
    EXPECT_EQ(bridge_->stop(), 0) << bridge_->err();
    return bridge_->out();
  }
  Process& rig_process() { return *rig_; }
  Process& bridge_process() { return *bridge_; }
  cyclone::Participant& participant() { return *dp_; }
  cyclone::Topic& state_topic() { return *ts_; }
  cyclone::Topic& command_topic() { return *tc_; }
  int port() const { return port_; }
  int domain() const { return domain_; }
  const std::string& prefix() const { return prefix_; }

 private:
  int domain_, port_;
  std::string prefix_;
  std::optional<Process> rig_, bridge_;
  std::optional<cyclone::Participant> dp_;
  std::optional<cyclone::Topic> ts_, tc_, tl_, te_, tr_, tstat_;
  std::optional<cyclone::Reader<rdip_rt_State>> state_;
  std::optional<cyclone::Writer<rdip_rt_Command>> command_;
  std::optional<cyclone::Writer<rdip_rt_LifecycleRequest>> lifecycle_;
  std::optional<cyclone::Writer<rdip_rt_EStop>> estop_, release_;
  std::optional<cyclone::Reader<rdip_rt_BridgeStats>> stats_;
  std::optional<rdip_rt_State> last_;
  std::optional<rdip_rt_BridgeStats> last_stats_;
  unsigned long long seq_ = 0;
};

constexpr unsigned kMotor = rdip_rt_STATE_FLAG_MOTOR_ENABLED;

TEST(RtBridge, LifecycleDrivesTheMotorOnlyWhenActive) {
  Rig r(70, 6200);
  ASSERT_TRUE(r.until([](const auto& s) { return s.lifecycle == rdip_rt_LIFECYCLE_INACTIVE && !(s.flags & kMotor); }, 2000ms));
  r.command(10.0);  // ignored while INACTIVE
  std::this_thread::sleep_for(100ms);
  EXPECT_LT(std::abs(r.latest()->dtheta), 0.05);
  r.request(rdip_rt_TRANSITION_ACTIVATE);
  ASSERT_TRUE(r.until([](const auto& s) { return s.lifecycle == rdip_rt_LIFECYCLE_ACTIVE; }, 2000ms));
  ASSERT_TRUE(r.until([](const auto& s) { return s.dtheta > 0.5 && (s.flags & kMotor); }, 2000ms, [&] { r.command(10.0); }));
  r.request(rdip_rt_TRANSITION_DEACTIVATE);
  ASSERT_TRUE(r.until([](const auto& s) { return s.lifecycle == rdip_rt_LIFECYCLE_INACTIVE && !(s.flags & kMotor); }, 3000ms));
  EXPECT_LT(std::abs(r.latest()->dtheta), 0.2);
}

TEST(RtBridge, StaleCommandBringsTheArmToRestUnderTheBoundedDeceleration) {
  Rig r(71, 6210, {"--stale-timeout-ms", "50", "--stop-decel", "20"});
  r.request(rdip_rt_TRANSITION_ACTIVATE);
  ASSERT_TRUE(r.until([](const auto& s) { return s.lifecycle == rdip_rt_LIFECYCLE_ACTIVE; }, 2000ms));
  ASSERT_TRUE(r.until([](const auto& s) { return s.dtheta > 4.0; }, 5000ms, [&] {
    r.command(20.0);
    std::this_thread::sleep_for(8ms);
  })) << "lifecycle " << r.latest()->lifecycle << " flags " << r.latest()->flags << " dtheta " << r.latest()->dtheta;
  // No more commands: after 50 ms the bridge ramps down at 20 rad/s^2: 4 rad/s in about 0.2 s.
  double max_u_stale = 0.0;
  bool stale_seen = false;
  ASSERT_TRUE(r.until([&](const auto& s) {
    if (s.flags & rdip_rt_STATE_FLAG_COMMAND_STALE) stale_seen = true, max_u_stale = std::max(max_u_stale, std::abs(s.u));
    return stale_seen && std::abs(s.dtheta) < 0.1;
  }, 3000ms));
  EXPECT_LE(max_u_stale, 20.0 + 1e-9);
  EXPECT_EQ(r.latest()->lifecycle, rdip_rt_LIFECYCLE_ACTIVE);
  ASSERT_TRUE(eventually([&] { auto s = r.stats(); return s && s->stale_events >= 2; }, 2000ms));  // start + this
}

TEST(RtBridge, SpeedLimitTripsToFaultAndResetNeedsRest) {
  Rig r(72, 6220, {"--max-arm-speed", "3"});
  r.request(rdip_rt_TRANSITION_ACTIVATE);
  ASSERT_TRUE(r.until([](const auto& s) { return s.lifecycle == rdip_rt_LIFECYCLE_ACTIVE; }, 2000ms));
  ASSERT_TRUE(r.until([](const auto& s) { return s.lifecycle == rdip_rt_LIFECYCLE_FAULT; }, 3000ms, [&] {
    r.command(30.0);
    std::this_thread::sleep_for(5ms);
  }));
  EXPECT_TRUE(r.latest()->flags & rdip_rt_STATE_FLAG_SPEED_TRIP);
  r.request(rdip_rt_TRANSITION_ACTIVATE);  // refused in FAULT
  ASSERT_TRUE(r.until([](const auto& s) { return std::abs(s.dtheta) < 0.05 && !(s.flags & kMotor); }, 3000ms,
                      [&] { r.command(30.0); }));
  EXPECT_EQ(r.latest()->lifecycle, rdip_rt_LIFECYCLE_FAULT);
  r.request(rdip_rt_TRANSITION_RESET);
  ASSERT_TRUE(r.until([](const auto& s) { return s.lifecycle == rdip_rt_LIFECYCLE_INACTIVE; }, 2000ms));
  const std::string json = r.stop_bridge();
  EXPECT_EQ(json_number(json, "speed_trips"), 1) << json;
  EXPECT_EQ(json_number(json, "rig_faults"), 0) << json;  // the bridge's own limit (3) fired, not the rig's (30)
  EXPECT_GT(json_number(json, "last_trip_dtheta"), 3.0) << json;
  EXPECT_LT(json_number(json, "last_trip_dtheta"), 3.5) << json;
  const std::string said = r.bridge_process().err();  // the trip names its guard on stderr
  EXPECT_NE(said.find("FAULT at loop"), std::string::npos) << said;
  EXPECT_NE(said.find("(limit 3.0), rig fault flag 0"), std::string::npos) << said;
}

TEST(RtBridge, EStopLatchesRampsToRestAndNeedsReleaseAndActivate) {
  Rig r(73, 6230);
  r.request(rdip_rt_TRANSITION_ACTIVATE);
  ASSERT_TRUE(r.until([](const auto& s) { return s.dtheta > 2.0; }, 3000ms, [&] {
    r.command(20.0);
    std::this_thread::sleep_for(5ms);
  }));
  r.estop(true);
  ASSERT_TRUE(r.until([](const auto& s) { return s.lifecycle == rdip_rt_LIFECYCLE_ESTOP; }, 2000ms, [&] { r.command(20.0); }));
  ASSERT_TRUE(r.until([](const auto& s) { return std::abs(s.dtheta) < 0.05 && !(s.flags & kMotor); }, 3000ms,
                      [&] { r.command(20.0); }));
  r.request(rdip_rt_TRANSITION_ACTIVATE);  // refused while engaged
  r.on_press_topic(false);                  // not a release: only estop_release releases
  std::this_thread::sleep_for(100ms);
  EXPECT_EQ(r.latest()->lifecycle, rdip_rt_LIFECYCLE_ESTOP);
  r.estop(false);
  ASSERT_TRUE(r.until([](const auto& s) { return s.lifecycle == rdip_rt_LIFECYCLE_INACTIVE; }, 2000ms));
  r.request(rdip_rt_TRANSITION_ACTIVATE);
  ASSERT_TRUE(r.until([](const auto& s) { return s.lifecycle == rdip_rt_LIFECYCLE_ACTIVE; }, 2000ms));
  EXPECT_EQ(json_number(r.stop_bridge(), "estops"), 1);
}

TEST(RtBridge, MalformedAndUntaggedPacketsAreRefusedAndCounted) {
  Rig r(74, 6240);
  auto sock = rig::UdpSocket::bind("127.0.0.1", 0);
  ASSERT_TRUE(sock);
  auto bridge = rig::make_endpoint("127.0.0.1", r.port() + 1);
  auto rig_ep = rig::make_endpoint("127.0.0.1", r.port());
  ASSERT_TRUE(bridge && rig_ep);
  rig::Buffer b;
  // To the bridge: a short packet, a corrupted one, and telemetry without a tag (the link is
  // authenticated; replays, sequence jumps and other senders: tests/rig_link_test.cpp).
  const std::uint8_t junk[5] = {1, 2, 3, 4, 5};
  sock->send(junk, *bridge);
  std::size_t n = rig::encode(rig::TelemetryPacket{.seq = 1}, b);
  b[20] ^= 0x40;
  sock->send({b.data(), n}, *bridge);
  for (int i = 0; i < 3; ++i) {
    n = rig::encode(rig::TelemetryPacket{.seq = 1u + static_cast<std::uint32_t>(i)}, b);
    sock->send({b.data(), n}, *bridge);
  }
  // To the rig: the same kinds of damage on command packets.
  sock->send(junk, *rig_ep);
  n = rig::encode(rig::CommandPacket{.seq = 1}, b);
  b[n - 1] ^= 1;
  sock->send({b.data(), n}, *rig_ep);
  std::this_thread::sleep_for(200ms);
  // The link keeps working.
  EXPECT_TRUE(r.until([](const auto& s) { return !(s.flags & rdip_rt_STATE_FLAG_RIG_LINK_LOST); }, 1000ms));
  const std::string json = r.stop_bridge();
  EXPECT_GE(json_number(json, "rx_malformed"), 1) << json;
  EXPECT_GE(json_number(json, "rx_bad_checksum"), 1) << json;
  EXPECT_GE(json_number(json, "rx_bad_tag"), 3) << json;
  r.rig_process().stop();
  const std::string summary = r.rig_process().err();
  std::smatch m;
  ASSERT_TRUE(std::regex_search(summary, m, std::regex("(\\d+) malformed"))) << summary;
  EXPECT_GE(std::stoi(m[1]), 2) << summary;
}

TEST(RtBridge, BadConfigurationsExitWithStatus2AndOneLine) {
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{RDIP_BRIDGE, "--stop-decel", "100", "--no-realtime"}, "--stop-decel (100) must be <= --u-max (50)"},
      {{RDIP_BRIDGE, "--no-realtime", "--priority", "50"}, "--priority takes effect only without --no-realtime"},
      {{RDIP_BRIDGE, "--rate-estimator", "kalman", "--no-realtime"},
       "--rate-estimator: kalman not in {difference,compensated,observer}"},
      {{RDIP_BRIDGE, "--rate-estimator", "observer", "--observer-bandwidth", "0", "--no-realtime"},
       "--observer-bandwidth: must be in (0, 2000], got 0"},
      {{RDIP_BRIDGE, "--rate-estimator", "difference", "--observer-dead-zone", "0.5", "--no-realtime"},
       "--observer-dead-zone takes effect only with --rate-estimator observer, not difference"},
      {{RDIP_BRIDGE, "--observer-rest-bandwidth", "3000", "--no-realtime"},
       "--observer-rest-bandwidth: must be in [0, 2000], got 3000"},
      {{RDIP_BRIDGE, "--observer-rest-arm-speed", "-1", "--no-realtime"},
       "--observer-rest-arm-speed: must be in [0, 100], got -1"},
      {{RDIP_BRIDGE, "--set", "M1=-1", "--no-realtime"}, "params: M1 must be > 0"},
      {{RDIP_BRIDGE, "--rate-estimator", "compensated", "--observer-bandwidth", "200", "--no-realtime"},
       "--observer-bandwidth takes effect only with --rate-estimator observer, not compensated"},
      {{RDIP_VIRTUAL_RIG, "--x0", "1,2"}, "--x0"},
      {{RDIP_VIRTUAL_RIG, "--x0", "0,nan,0,0,0,0"}, "--x0 needs six finite numbers"},
      {{RDIP_CONTROLLER, "--mode", "policy"}, "--policy"},
      {{RDIP_CONTROLLER, "--mode", "policy", "--policy", "/nonexistent.rdpol"}, "/nonexistent.rdpol"},
      {{RDIP_CONTROLLER, "--mode", "lqr", "--plan"}, "--plan needs policy mode"},
      {{RDIP_CONTROLLER, "--mode", "policy", "--policy", "x.rdpol", "--plan", "--plan-samples", "1"},
       "--plan-samples: must be in [2, 65536], got 1"},
      {{RDIP_CONTROLLER, "--mode", "policy", "--policy", "x.rdpol", "--plan", "--plan-latency-ms", "12"},
       "--plan-latency-ms (12) must be < --period-ms (10)"},
      // An option of another mode is refused, not ignored (an operator would believe a policy runs).
      {{RDIP_CONTROLLER, "--mode", "lqr", "--policy", "/nonexistent.rdpol"}, "--policy takes effect only with --mode policy"},
      {{RDIP_CONTROLLER, "--mode", "policy", "--policy", "x.rdpol", "--plan-samples", "8"},
       "--plan-samples takes effect only with --plan"},
  };
  for (const auto& [argv, says] : cases) expect_refused(argv, says);
  // A report folder that cannot be made is refused before the rig moves.
  const std::string a_file = (std::filesystem::temp_directory_path() / "rt_out_is_a_file").string();
  std::ofstream(a_file) << "x";
  expect_refused({RDIP_RUNNER, RDIP_SOURCE_DIR "/scenarios/lqr_hold_recover_ep3.yaml", "--out", a_file, "--wait", "1"},
                 "is not a folder that can be made or written");
  std::filesystem::remove(a_file);
  const std::string bad = (std::filesystem::temp_directory_path() / "rt_bad_scenario.yaml").string();
  std::ofstream(bad) << "name: x\nduration: 5\nevents: [{at: 7, target: 9}]\n";
  const auto r = run_command({RDIP_RUNNER, bad});
  std::filesystem::remove(bad);
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("events[0].at = 7 is outside [0, 5]"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("events[0].target = 9"), std::string::npos) << r.err;
}

// A bad value on the command line of a real-time service is refused as it is parsed, naming the
// flag as typed ("WHO: --flag: ... got VALUE"), not a field of the configuration; one option
// against another names both. --duration 1: a check that let a value through ends the run.
TEST(RtBridge, BadOptionValuesAreRefusedNamingTheFlag) {
  struct Case {
    std::vector<std::string> argv;
    std::string says;
  };
  const std::vector<Case> cases{
      // The timeouts are read as numbers (a non-number once aborted the bridge, exit 134).
      {{RDIP_BRIDGE, "--stale-timeout-ms", "abc"}, "hardware_bridge: --stale-timeout-ms: must be a number > 0, got abc"},
      {{RDIP_BRIDGE, "--link-timeout-ms", "1e400"}, "hardware_bridge: --link-timeout-ms: must be a number > 0, got 1e400"},
      {{RDIP_BRIDGE, "--period-ms", "0.01"}, "hardware_bridge: --period-ms: must be in [0.1, 100], got 0.01"},
      {{RDIP_BRIDGE, "--rate-window", "64"}, "hardware_bridge: --rate-window: must be in [1, 63], got 64"},
      {{RDIP_BRIDGE, "--u-max", "0"}, "hardware_bridge: --u-max: must be in (0, 1000], got 0"},
      {{RDIP_BRIDGE, "--priority", "0"}, "hardware_bridge: --priority: must be in [1, 99], got 0"},
      {{RDIP_BRIDGE, "--period-ms", "1", "--state-deadline-ms", "0.5"},
       "hardware_bridge: --state-deadline-ms (0.5) must be >= --period-ms (1)"},
      {{RDIP_BRIDGE, "--u-max", "20", "--stop-decel", "30"}, "hardware_bridge: --stop-decel (30) must be <= --u-max (20)"},
      {{RDIP_CONTROLLER, "--mode", "pid"}, "controller: --mode: pid not in {lqr,policy}"},
      {{RDIP_CONTROLLER, "--period-ms", "0.5"}, "controller: --period-ms: must be in [1, 100], got 0.5"},
      {{RDIP_CONTROLLER, "--plan", "--plan-samples", "1e9"}, "controller: --plan-samples: must be in [2, 65536], got 1e9"},
      {{RDIP_CONTROLLER, "--plan", "--plan-horizon", "1e9"}, "controller: --plan-horizon: must be in [1, 10000], got 1e9"},
      {{RDIP_CONTROLLER, "--lqr-q", "1", "1", "1", "1", "1", "nan"},
       "controller: --lqr-q: must be a finite number >= 0, got nan"},
      {{RDIP_CONTROLLER, "--catch-angle", "4"}, "controller: --catch-angle: must be in (0, 3.15], got 4"},
      {{RDIP_CONTROLLER, "--catch-rule", "ball"}, "controller: --catch-rule: must be box or level, got ball"},
      {{RDIP_CONTROLLER, "--period-ms", "10", "--command-deadline-ms", "5"},
       "controller: --command-deadline-ms (5) must be >= --period-ms (10)"},
      {{RDIP_VIRTUAL_RIG, "--seed", "-1"}, "virtual_rig: --seed: must be a whole number >= 0, got -1"},
      {{RDIP_VIRTUAL_RIG, "--latency-ms", "300"}, "virtual_rig: --latency-ms: must be in [0, 256], got 300"},
      {{RDIP_VIRTUAL_RIG, "--count-noise", "101"}, "virtual_rig: --count-noise: must be in [0, 100], got 101"},
      {{RDIP_VIRTUAL_RIG, "--hold-ms", "-5"}, "virtual_rig: --hold-ms: must be a whole number >= 0, got -5"},
      {{RDIP_RUNNER, "--domain", "233"}, "scenario_runner: --domain: must be in [0, 232], got 233"},
      {{RDIP_RUNNER, "--wait", "0"}, "scenario_runner: --wait: must be a number > 0 (or inf), got 0"},
  };
  for (Case c : cases) {
    if (c.argv[0] != RDIP_RUNNER) c.argv.push_back("--duration"), c.argv.push_back("1");
    const auto r = run_command(c.argv);
    EXPECT_EQ(r.exit_code, 2) << c.says << "\n" << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << r.err;
    EXPECT_EQ(split_lines(r.err).size(), 1u) << r.err;
  }
}

// Policy mode: the controller runs an exported policy on the Eq. 13 observation of the State it
// answers; the test rebuilds that observation (libs/policy/observation.h) and checks the action.
TEST(RtController, PolicyModeActsOnTheEq13ObservationOfTheState) {
  tqc::TqcOptions o;
  o.obs_size = 10;
  o.actor_hidden = {16, 16};
  o.critic_hidden = {16, 16};
  auto agent = tqc::Agent::create(o);
  ASSERT_TRUE(agent) << agent.message();
  policy::PolicyInfo info;
  info.rate_scale = 0.5f;
  auto policy = tqc::export_policy(*agent, info);
  const std::string path = (std::filesystem::temp_directory_path() / "rt_policy_test.rdpol").string();
  ASSERT_TRUE(policy.save(path).ok());

  Rig r(77, 6270);
  auto states = must(cyclone::Reader<rdip_rt_State>::create(
      r.participant(), r.state_topic(),
      {cyclone::QosSpec::Reliability::kBestEffort, cyclone::QosSpec::Durability::kVolatile, 512, std::nullopt}));
  auto commands = must(cyclone::Reader<rdip_rt_Command>::create(r.participant(), r.command_topic(),
                                                                {cyclone::QosSpec::Reliability::kReliable,
                                                                 cyclone::QosSpec::Durability::kVolatile, 64, std::nullopt}));
  Process controller(as({RDIP_CONTROLLER, "--mode", "policy", "--policy", path, "--no-fallback", "--target", "3",
                         "--domain", "77", "--topic-prefix", r.prefix()},
                        "controller"));
  std::vector<rdip_rt_State> seen;
  int checked = 0;
  const auto end = std::chrono::steady_clock::now() + 10s;
  while (checked < 20 && std::chrono::steady_clock::now() < end) {
    rdip_rt_State st;
    while (states.take_one(st)) seen.push_back(st);
    rdip_rt_Command c;
    while (commands.take_one(c)) {
      ASSERT_EQ(c.mode, 1);
      ASSERT_EQ(c.target_ep, 3);
      for (auto it = seen.rbegin(); it != seen.rend(); ++it) {
        if (it->stamp_ns != c.state_stamp_ns) continue;
        float obs[10], a = 0;
        policy::write_observation<model::FastTrig>({it->theta, it->alpha, it->beta, it->dtheta, it->dalpha, it->dbeta},
                                                3, policy::EpEncoding::kScalar, 0.5, obs);
        policy.act(obs, 1, &a);
        EXPECT_NEAR(c.u, 50.0 * a, 1e-4);
        ++checked;
        break;
      }
    }
    std::this_thread::sleep_for(2ms);
  }
  EXPECT_GE(checked, 20);
  EXPECT_EQ(controller.stop(), 0) << controller.err();
  // A policy whose input size does not fit the observation is refused at start.
  o.obs_size = 7;
  auto wrong = tqc::Agent::create(o);
  ASSERT_TRUE(wrong);
  ASSERT_TRUE(tqc::export_policy(*wrong, {}).save(path).ok());
  auto bad = run_command({RDIP_CONTROLLER, "--mode", "policy", "--policy", path});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("has 7 inputs"), std::string::npos) << bad.err;
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace rdip::test
