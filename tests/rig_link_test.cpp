// The rig link's defences with the real processes (issue 24, item 4; docs/rig_protocol.md): the
// real virtual_rig and hardware_bridge on real UDP sockets, the test standing in for the other end
// of the link or for a rogue sender. Domains 180..189, UDP ports 47100..47199 (a block of 10 per
// test); temp files under rdip_link_keys/riglink_*.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <regex>
#include <sys/stat.h>
#include <thread>
#include <vector>

#include "control/rt_loop.h"
#include "cyclone/rt_topics.h"
#include "rig_protocol/link_key.h"
#include "rig_protocol/packet.h"
#include "rig_protocol/udp.h"
#include "rt_process.h"
#include "test_util/run_command.h"

namespace rdip::test {
namespace {

using namespace std::chrono_literals;

// The number before " what" in the rig's summary ("N what"), -1 when absent.
double summary_number(const std::string& summary, const std::string& what) {
  std::smatch m;
  if (!std::regex_search(summary, m, std::regex("(\\d+) " + what))) return -1;
  return std::stod(m[1]);
}

rig::Endpoint local(int port) { return *rig::make_endpoint("127.0.0.1", port); }

rig::UdpSocket bound(int port) {
  auto s = rig::UdpSocket::bind("127.0.0.1", port);
  EXPECT_TRUE(s) << s.message();
  return std::move(*s);
}

// One end of the link played by the test: a socket, the key it signs with (none: plain packets).
class Sender {
 public:
  Sender(int port, const rig::HmacSha256* key) : sock_(bound(port)), key_(key) {}
  template <class Packet>
  void send(const Packet& p, int to_port, const rig::HmacSha256* key) {
    rig::Buffer b;
    const std::size_t n = rig::encode(p, b, key);
    sock_.send({b.data(), n}, local(to_port));
  }
  template <class Packet>
  void send(const Packet& p, int to_port) { send(p, to_port, key_); }
  rig::UdpSocket& socket() { return sock_; }

 private:
  rig::UdpSocket sock_;
  const rig::HmacSha256* key_;
};

rig::HmacSha256 key_of(const std::string& path) {
  auto k = rig::read_link_key(path);
  EXPECT_TRUE(k) << k.message();
  return rig::HmacSha256(k ? *k : rig::LinkKey{});
}

// A key that is not the link's: every byte `fill`.
rig::HmacSha256 wrong_key(std::uint8_t fill) {
  rig::LinkKey k;
  k.fill(fill);
  return rig::HmacSha256(k);
}

// The bridge's State stream on `domain`: every sample taken.
class StateReader {
 public:
  StateReader(int domain, const std::string& prefix) {
    auto p = cyclone::Participant::create(domain);
    EXPECT_TRUE(p) << p.message();
    dp_.emplace(std::move(*p));
    auto t = cyclone::Topic::create(*dp_, &rdip_rt_State_desc, cyclone::RtTopicNames{prefix}.state());
    EXPECT_TRUE(t) << t.message();
    topic_.emplace(std::move(*t));
    auto r = cyclone::Reader<rdip_rt_State>::create(*dp_, *topic_, cyclone::qos::state(50ms));
    EXPECT_TRUE(r) << r.message();
    reader_.emplace(std::move(*r));
  }
  // Takes every State waiting; calls f on each; the number taken.
  int drain(const std::function<void(const rdip_rt_State&)>& f) {
    rdip_rt_State s;
    int n = 0;
    while (reader_->take_one(s)) f(s), ++n;
    return n;
  }

 private:
  std::optional<cyclone::Participant> dp_;
  std::optional<cyclone::Topic> topic_;
  std::optional<cyclone::Reader<rdip_rt_State>> reader_;
};

// The rig side: the test plays the bridge (paired from port+1) and a rogue (port+2) against the
// real virtual rig, on an authenticated or an insecure link.
class RigSide : public ::testing::TestWithParam<bool> {};

TEST_P(RigSide, TheRigRefusesReplaysJumpsAndOtherPortsAndKeepsItsPeer) {
  const bool authenticated = GetParam();
  const int port = authenticated ? 47100 : 47110;
  const std::string key_file = make_link_key("riglink_rig_side");
  const rig::HmacSha256 key = key_of(key_file);
  const rig::HmacSha256* k = authenticated ? &key : nullptr;
  std::vector<std::string> argv{RDIP_VIRTUAL_RIG, "--port", std::to_string(port), "--no-dds"};
  if (authenticated)
    argv.insert(argv.end(), {"--link-key", key_file, "--insecure"});
  else
    argv.push_back("--insecure-link");
  Process rig(argv);
  std::this_thread::sleep_for(200ms);
  Sender bridge(port + 1, k), rogue(port + 2, k);

  // Telemetry comes back to the paired bridge only; on an authenticated link tagged with the key.
  std::optional<rig::TelemetryPacket> last;
  bool ever_enabled_after_off = false, wrong_seq_applied = false, telemetry_refused = false;
  std::uint32_t newest_good = 0, off_from = 0;
  const auto read_telemetry = [&] {
    rig::Buffer b;
    rig::Endpoint from;
    for (long n; (n = bridge.socket().recv(b, from)) >= 0;) {
      rig::TelemetryPacket t;
      if (n > static_cast<long>(b.size()) || rig::decode({b.data(), static_cast<std::size_t>(n)}, t, k) != rig::DecodeError::kNone) {
        telemetry_refused = true;
        continue;
      }
      if (off_from && t.command_seq >= off_from && (t.status & rig::kStatusMotorEnabled)) ever_enabled_after_off = true;
      if (t.command_seq > newest_good) wrong_seq_applied = true;  // something not ours was applied
      last = t;
    }
  };
  std::uint32_t seq = 0;
  const auto good = [&](bool enable, float u) {
    rig::CommandPacket p{.seq = ++seq, .stamp_ns = control::monotonic_ns(), .flags = std::uint8_t(enable ? rig::kCommandEnableMotor : 0), .value = u};
    newest_good = seq;
    bridge.send(p, port);
    return p;
  };
  // 1. The motor on at u = 5 for 100 ms; these packets are kept for replay.
  std::vector<rig::CommandPacket> recorded;
  for (int i = 0; i < 100; ++i) {
    recorded.push_back(good(true, 5.0f));
    std::this_thread::sleep_for(1ms);
    read_telemetry();
  }
  ASSERT_TRUE(last) << "no telemetry from the rig: " << rig.err();
  // 2. The motor off for 300 ms.
  off_from = seq + 1;
  for (int i = 0; i < 300; ++i) {
    good(false, 0.0f);
    std::this_thread::sleep_for(1ms);
    read_telemetry();
  }
  ASSERT_TRUE(last && !(last->status & rig::kStatusMotorEnabled));
  // 3. For 300 ms, beside each packet of the bridge: a replay of phase 1, a replay of the bridge's
  // previous packet, a valid packet from another port and, every 10 ms, one 10^9 ahead; all of
  // them with the motor on. None may be applied, and the bridge must keep the rig.
  int replays = 0, foreign = 0, jumps = 0;
  for (int i = 0; i < 300; ++i) {
    const rig::CommandPacket p = good(false, 0.0f);
    bridge.send(recorded[static_cast<std::size_t>(i) % recorded.size()], port), ++replays;
    rig::CommandPacket again = p;  // the newest sequence number again, the motor on
    again.flags = rig::kCommandEnableMotor, again.value = 30.0f;
    bridge.send(again, port), ++replays;
    rogue.send(rig::CommandPacket{.seq = seq + 1, .stamp_ns = control::monotonic_ns(),
                                  .flags = rig::kCommandEnableMotor, .value = 30.0f},
               port), ++foreign;
    if (i % 10 == 5)
      bridge.send(rig::CommandPacket{.seq = seq + 1'000'000'000u, .stamp_ns = control::monotonic_ns(),
                                     .flags = rig::kCommandEnableMotor, .value = 30.0f},
                  port), ++jumps;
    std::this_thread::sleep_for(1ms);
    read_telemetry();
  }
  // 4. The bridge alone again: the rig follows it (within a few packets; 2 s for a loaded machine).
  bool follows = false;
  for (int i = 0; i < 2000 && !follows; ++i) {
    good(false, 0.0f);
    std::this_thread::sleep_for(1ms);
    read_telemetry();
    follows = last && last->command_seq + 10 >= newest_good;
  }
  EXPECT_TRUE(follows) << "the rig stopped following its bridge (locked out)";
  EXPECT_FALSE(telemetry_refused) << "telemetry the bridge could not verify";
  EXPECT_FALSE(ever_enabled_after_off) << "a refused packet turned the motor on";
  EXPECT_FALSE(wrong_seq_applied) << "the rig applied a command the bridge never sent";
  ASSERT_TRUE(last);
  // The rig's telemetry is tagged exactly when the link is authenticated.
  if (authenticated) {
    rig::Buffer b;
    const std::size_t n = rig::encode(*last, b, &key);
    rig::TelemetryPacket t;
    EXPECT_EQ(rig::decode({b.data(), n}, t), rig::DecodeError::kUnexpectedTag);
  }
  ASSERT_EQ(rig.stop(), 0) << rig.err();
  const std::string summary = rig.err();
  EXPECT_GE(summary_number(summary, "foreign"), foreign * 0.9) << summary;
  EXPECT_GE(summary_number(summary, "out of"), replays * 0.9) << summary;  // "N out of order"
  EXPECT_GE(summary_number(summary, "sequence jumps"), jumps * 0.9) << summary;
  EXPECT_NE(summary.find(authenticated ? "link authenticated" : "link insecure"), std::string::npos) << summary;
}

INSTANTIATE_TEST_SUITE_P(RigLink, RigSide, ::testing::Values(true, false),
                         [](const auto& i) { return i.param ? "Authenticated" : "Insecure"; });

// The bridge side: the test plays the rig (on the bridge's --rig-port) and the rogues.
TEST(RigLink, TheBridgeRefusesForgedReplayedForeignAndJumpingTelemetryAndKeepsTheRig) {
  use_loopback_cyclone();
  const int port = 47120, domain = 181;
  const std::string prefix = "riglink_test/181", key_file = make_link_key("riglink_bridge_side");
  const rig::HmacSha256 key = key_of(key_file);
  const rig::HmacSha256 wrong = wrong_key(0x5a);
  Sender rig(port, &key), rogue(port + 2, &key);
  StateReader states(domain, prefix);
  Process bridge({RDIP_BRIDGE, "--rig-port", std::to_string(port), "--port", std::to_string(port + 1), "--domain",
                  std::to_string(domain), "--topic-prefix", prefix, "--no-realtime", "--link-timeout-ms", "500",
                  "--link-key", key_file, "--insecure"});
  // The real rig's arm turns slowly forward (a quarter count per packet); every rogue packet says
  // -3000 counts, and a replayed one is older: any of them accepted shows as theta < 0 or a step back.
  double min_theta = 0, last_theta = 0;
  bool went_back = false, link_lost = false;
  int n_states = 0;
  const auto watch = [&](const rdip_rt_State& s) {
    min_theta = std::min(min_theta, s.theta);
    went_back |= s.theta < last_theta - 1e-12;
    last_theta = s.theta;
    link_lost = s.flags & rdip_rt_STATE_FLAG_RIG_LINK_LOST;
  };
  std::uint32_t seq = 0;
  int forged = 0, foreign = 0, replays = 0, jumps = 0;
  std::vector<rig::TelemetryPacket> sent;
  const auto rogue_tele = [&](std::uint32_t s) {
    return rig::TelemetryPacket{.seq = s, .stamp_ns = control::monotonic_ns(), .counts_theta = -3000};
  };
  std::this_thread::sleep_for(300ms);
  for (int i = 0; i < 800; ++i) {
    sent.push_back({.seq = ++seq, .stamp_ns = control::monotonic_ns(), .counts_theta = i / 4});
    rig.send(sent.back(), port + 1);
    if (i >= 200) {
      rig.send(rogue_tele(seq + 1), port + 1, &wrong), ++forged;   // the rig's port, a wrong key
      rig.send(rogue_tele(seq + 1), port + 1, nullptr), ++forged;  // the rig's port, no tag
      rogue.send(rogue_tele(seq + 1), port + 1), ++foreign;        // another port, the right key
      rig.send(sent[sent.size() - 1 - static_cast<std::size_t>(i % 180)], port + 1), ++replays;  // byte-identical
      if (i % 20 == 0) rig.send(rogue_tele(seq + 1'000'000'000u), port + 1), ++jumps;
    }
    std::this_thread::sleep_for(1ms);
    n_states += states.drain(watch);
  }
  std::this_thread::sleep_for(50ms);
  n_states += states.drain(watch);
  EXPECT_GT(n_states, 200) << bridge.err();
  EXPECT_EQ(min_theta, 0.0) << "a rogue packet reached the State";
  EXPECT_FALSE(went_back) << "a replayed packet reached the State";
  EXPECT_GT(last_theta, 0.05) << "the real rig's packets stopped reaching the State";
  EXPECT_FALSE(link_lost) << "the real rig was locked out";
  ASSERT_EQ(bridge.stop(), 0) << bridge.err();
  const std::string json = bridge.out();
  EXPECT_GE(json_number(json, "rx_bad_tag"), forged * 0.9) << json;
  EXPECT_GE(json_number(json, "rx_foreign"), foreign * 0.9) << json;
  EXPECT_GE(json_number(json, "rx_out_of_order"), replays * 0.9) << json;
  EXPECT_GE(json_number(json, "rx_seq_jumps"), jumps * 0.9) << json;
  EXPECT_EQ(json_number(json, "link_losses"), 0) << json;
  EXPECT_NE(json.find("\"link_authenticated\": true"), std::string::npos) << json;
  const std::string said = bridge.err();  // the first of each kind is named, once
  EXPECT_NE(said.find("refused telemetry from 127.0.0.1:" + std::to_string(port + 2) +
                      ": not the rig's address and port (counted in rx_foreign"),
            std::string::npos)
      << said;
  EXPECT_NE(said.find("authentication tag missing or wrong (counted in rx_bad_tag"), std::string::npos) << said;
  EXPECT_LE(split_lines(said).size(), 6u) << said;
}

// Only bad packets: the bridge goes to the link-lost fault as if the rig were silent; the same
// stream with the right key keeps it ACTIVE (so the check can fail).
TEST(RigLink, ABridgeThatHearsOnlyBadPacketsLosesTheLink) {
  use_loopback_cyclone();
  const std::string key_file = make_link_key("riglink_link_lost");
  const rig::HmacSha256 key = key_of(key_file);
  const rig::HmacSha256 wrong = wrong_key(0xa5);
  const auto run = [&](const rig::HmacSha256& signer, int port, int domain) {
    Sender rig(port, &signer);
    Process bridge({RDIP_BRIDGE, "--rig-port", std::to_string(port), "--port", std::to_string(port + 1), "--domain",
                    std::to_string(domain), "--topic-prefix", "riglink_test/" + std::to_string(domain),
                    "--no-realtime", "--autostart", "--link-timeout-ms", "500", "--duration", "1.5",
                    "--link-key", key_file, "--insecure"});
    std::uint32_t seq = 0;
    for (const auto end = std::chrono::steady_clock::now() + 2500ms; std::chrono::steady_clock::now() < end && bridge.running();) {
      rig.send(rig::TelemetryPacket{.seq = ++seq, .stamp_ns = control::monotonic_ns()}, port + 1);
      std::this_thread::sleep_for(1ms);
    }
    EXPECT_EQ(bridge.wait(5), 0) << bridge.err();
    return bridge.out();
  };
  const std::string bad = run(wrong, 47130, 182);
  EXPECT_GE(json_number(bad, "rx_bad_tag"), 500) << bad;
  EXPECT_GE(json_number(bad, "link_losses"), 1) << bad;
  EXPECT_NE(bad.find("\"lifecycle\": \"FAULT\""), std::string::npos) << bad;
  const std::string good = run(key, 47140, 183);
  EXPECT_EQ(json_number(good, "rx_bad_tag"), 0) << good;
  EXPECT_EQ(json_number(good, "link_losses"), 0) << good;
  EXPECT_NE(good.find("\"lifecycle\": \"ACTIVE\""), std::string::npos) << good;
}

// The whole link: the real bridge and rig share a key; a rogue that knows the layout (and, from
// another port, even the key) sends the rig motor-on commands at u = 30: the arm stays at rest.
TEST(RigLink, RogueCommandsToTheRealRigLeaveTheArmAtRest) {
  use_loopback_cyclone();
  const int port = 47150, domain = 184;
  const std::string prefix = "riglink_test/184", key_file = make_link_key("riglink_rogue");
  const rig::HmacSha256 key = key_of(key_file);
  const rig::HmacSha256 wrong = wrong_key(0x33);
  Process rig({RDIP_VIRTUAL_RIG, "--port", std::to_string(port), "--domain", std::to_string(domain), "--topic-prefix",
               prefix, "--link-key", key_file, "--insecure"});
  std::this_thread::sleep_for(200ms);
  StateReader states(domain, prefix);
  Process bridge({RDIP_BRIDGE, "--rig-port", std::to_string(port), "--port", std::to_string(port + 1), "--domain",
                  std::to_string(domain), "--topic-prefix", prefix, "--no-realtime", "--link-timeout-ms", "500",
                  "--autostart", "--link-key", key_file, "--insecure"});
  Sender rogue(port + 2, &wrong), insider(port + 3, &key);
  double max_speed = 0, max_theta = 0;
  int n_states = 0, sent_bad = 0, sent_foreign = 0;
  const auto watch = [&](const rdip_rt_State& s) {
    max_speed = std::max(max_speed, std::abs(s.dtheta));
    max_theta = std::max(max_theta, std::abs(s.theta));
  };
  std::this_thread::sleep_for(300ms);
  states.drain(watch);
  for (std::uint32_t i = 0; i < 600; ++i) {
    const rig::CommandPacket p{.seq = 1'000'000 + i, .stamp_ns = control::monotonic_ns(),
                               .flags = rig::kCommandEnableMotor, .value = 30.0f};
    rogue.send(p, port), ++sent_bad;                // the layout right, the tag wrong
    rogue.send(p, port, nullptr), ++sent_bad;       // no tag
    insider.send(p, port), ++sent_foreign;          // the right key, another port
    std::this_thread::sleep_for(1ms);
    n_states += states.drain(watch);
  }
  std::this_thread::sleep_for(50ms);
  n_states += states.drain(watch);
  EXPECT_GT(n_states, 200);
  EXPECT_LT(max_speed, 0.05) << "the arm moved";
  EXPECT_LT(max_theta, 0.01) << "the arm moved";
  ASSERT_EQ(bridge.stop(), 0) << bridge.err();
  EXPECT_EQ(json_number(bridge.out(), "link_losses"), 0) << bridge.out();
  ASSERT_EQ(rig.stop(), 0) << rig.err();
  const std::string summary = rig.err();
  EXPECT_GE(summary_number(summary, "bad tag"), sent_bad * 0.9) << summary;
  EXPECT_GE(summary_number(summary, "foreign"), sent_foreign * 0.9) << summary;
}

// A missing, open or malformed key file, or no explicit choice: one line naming it, exit 2, and
// the service never starts (nothing is bound, nothing is driven).
TEST(RigLink, AMissingOrBadKeyFileOrNoChoiceIsRefusedInOneLine) {
  const auto dir = std::filesystem::temp_directory_path() / "rdip_link_keys";
  std::filesystem::create_directories(dir);
  const std::string open_key = (dir / "riglink_open.key").string(), short_key = (dir / "riglink_short.key").string();
  std::ofstream(open_key) << std::string(64, 'a') << "\n";
  ::chmod(open_key.c_str(), 0644);
  std::ofstream(short_key) << "abc\n";
  ::chmod(short_key.c_str(), 0600);
  const std::string good = make_link_key("riglink_good");
  struct Case {
    std::vector<std::string> argv;
    std::string says;
  };
  const std::vector<Case> cases = {
      {{RDIP_BRIDGE, "--no-realtime"}, "hardware_bridge: the rig link needs --link-key FILE"},
      {{RDIP_VIRTUAL_RIG, "--no-dds"}, "virtual_rig: the rig link needs --link-key FILE"},
      {{RDIP_BRIDGE, "--no-realtime", "--link-key", good, "--insecure-link"},
       "hardware_bridge: --link-key and --insecure-link exclude each other"},
      {{RDIP_BRIDGE, "--no-realtime", "--link-key", "/nonexistent/rig.key"},
       "hardware_bridge: link key file /nonexistent/rig.key: No such file or directory"},
      {{RDIP_BRIDGE, "--no-realtime", "--link-key", open_key},
       "hardware_bridge: link key file " + open_key + " is accessible by group or others (mode 0644): chmod 600 it"},
      {{RDIP_VIRTUAL_RIG, "--no-dds", "--link-key", short_key},
       "virtual_rig: link key file " + short_key + " must hold 64 hex digits (32 bytes), found 3 characters"},
  };
  for (const Case& c : cases) {
    const auto r = run_command(c.argv);
    EXPECT_EQ(r.exit_code, 2) << c.says << "\n" << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << r.err;
    EXPECT_EQ(split_lines(r.err).size(), 1u) << r.err;
  }
}

}  // namespace
}  // namespace rdip::test
