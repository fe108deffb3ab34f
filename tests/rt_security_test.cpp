// DDS-Security on the real-time plane (issue 24, docs/security.md), with the real processes:
// virtual_rig and hardware_bridge joined as their identities from a folder the test makes, the
// test itself an operator (the runner's identity), and rt_intruder (tests/rt_intruder.cpp) as the
// participant that tries to drive the rig: unauthenticated, with a forged folder (its own CA), or
// authenticated as the read-only observer. And every service refuses bad security files with one
// line naming the file, and Cyclone itself refuses them too. Domains 190..193; UDP ports
// 47200..47231.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <functional>
#include <optional>
#include <regex>
#include <thread>
#include <tuple>
#include <utility>

#include "core/binary_io.h"
#include "cyclone/rt_topics.h"
#include "rt_process.h"
#include "rt_samples.h"
#include "security/files.h"
#include "security/pki.h"
#include "test_util/run_command.h"

namespace rdip::test {
namespace {

using namespace std::chrono_literals;
namespace fs = std::filesystem;

std::string json_text(const std::string& json, const std::string& key) {
  std::smatch m;
  if (!std::regex_search(json, m, std::regex("\"" + key + "\": \"([^\"]*)\""))) return "";
  return m[1];
}

template <class T>
T must(Result<T> r) {
  if (!r) ADD_FAILURE() << r.message();
  return std::move(r).value();
}

// A secured rig and bridge, and the test as an operator (runner identity) reading State.
class SecureRig {
 public:
  SecureRig(int domain, int port) : domain_(std::to_string(domain)), prefix_("rt_security/" + domain_) {
    use_loopback_cyclone();
    const std::string key = make_link_key("rt_security_" + domain_);
    rig_.emplace(cat({RDIP_VIRTUAL_RIG, "--port", std::to_string(port), "--domain", domain_, "--topic-prefix", prefix_,
                      "--link-key", key},
                     secure_as("rig")));
    std::this_thread::sleep_for(100ms);
    bridge_.emplace(cat({RDIP_BRIDGE, "--rig-port", std::to_string(port), "--port", std::to_string(port + 1), "--domain",
                         domain_, "--topic-prefix", prefix_, "--no-realtime", "--link-timeout-ms", "500", "--link-key", key},
                        secure_as("bridge")));
    auto p = cyclone::Participant::create(domain, security::SecurityFiles::in_folder(rt_security_dir(), "runner"));
    EXPECT_TRUE(p) << p.message();
    dp_.emplace(std::move(*p));
    const cyclone::RtTopicNames n{prefix_};
    ts_.emplace(must(cyclone::Topic::create(*dp_, &rdip_rt_State_desc, n.state())));
    tl_.emplace(must(cyclone::Topic::create(*dp_, &rdip_rt_LifecycleRequest_desc, n.lifecycle())));
    tr_.emplace(must(cyclone::Topic::create(*dp_, &rdip_rt_EStop_desc, n.estop_release())));
    state_.emplace(must(cyclone::Reader<rdip_rt_State>::create(*dp_, *ts_, cyclone::qos::state(50ms))));
    lifecycle_.emplace(must(cyclone::Writer<rdip_rt_LifecycleRequest>::create(*dp_, *tl_, cyclone::qos::event())));
    release_.emplace(must(cyclone::Writer<rdip_rt_EStop>::create(*dp_, *tr_, cyclone::qos::event())));
    EXPECT_TRUE(until([](const rdip_rt_State&) { return true; }, 8000ms)) << "no State from the secured bridge\n"
                                                                          << bridge_->err() << rig_->err();
    EXPECT_TRUE(test::eventually([&] { return lifecycle_->matched_readers() > 0 && release_->matched_readers() > 0; },
                                 3000ms, 5ms));
  }
  ~SecureRig() {
    dp_.reset();
    if (bridge_) bridge_->stop();
    if (rig_) rig_->stop();
  }
  // Polls the newest State until `f` holds; `each` sees every State taken on the way.
  bool until(const std::function<bool(const rdip_rt_State&)>& f, std::chrono::milliseconds limit) {
    return test::eventually([&] {
      rdip_rt_State s;
      while (state_->take_one(s)) {
        last_ = s;
        max_speed_ = std::max(max_speed_, std::abs(s.dtheta));
        max_u_ = std::max(max_u_, std::abs(s.u));
      }
      return last_ && f(*last_);
    }, limit, 2ms);
  }
  void request(rdip_rt_LifecycleTransition t) { lifecycle_->write(lifecycle_request(++seq_, t)); }
  void release() { release_->write(estop_sample(false)); }
  void activate() {
    request(rdip_rt_TRANSITION_ACTIVATE);
    ASSERT_TRUE(until([](const auto& s) { return s.lifecycle == rdip_rt_LIFECYCLE_ACTIVE; }, 3000ms));
  }
  std::string stop_bridge() {
    EXPECT_EQ(bridge_->stop(), 0) << bridge_->err();
    return bridge_->out();
  }
  std::vector<std::string> intruder(const std::vector<std::string>& extra) const {
    return cat({RDIP_INTRUDER, "--domain", domain_, "--topic-prefix", prefix_}, extra);
  }
  const rdip_rt_State& last() const { return *last_; }
  double max_speed() const { return max_speed_; }
  double max_u() const { return max_u_; }
  void reset_extremes() { max_speed_ = max_u_ = 0; }

 private:
  std::string domain_, prefix_;
  std::optional<Process> rig_, bridge_;
  std::optional<cyclone::Participant> dp_;
  std::optional<cyclone::Topic> ts_, tl_, tr_;
  std::optional<cyclone::Reader<rdip_rt_State>> state_;
  std::optional<cyclone::Writer<rdip_rt_LifecycleRequest>> lifecycle_;
  std::optional<cyclone::Writer<rdip_rt_EStop>> release_;
  std::optional<rdip_rt_State> last_;
  double max_speed_ = 0, max_u_ = 0;
  unsigned long long seq_ = 0;
};

// Runs `argv` in the background while the rig is watched; its stdout (one JSON line).
std::string run_while_watching(SecureRig& r, const std::vector<std::string>& argv) {
  Process p(argv);
  r.until([&](const auto&) { return !p.running(); }, 15000ms);
  EXPECT_EQ(p.wait(5), 0) << p.out() << p.err();
  return p.out();
}

TEST(RtSecurity, UnauthenticatedAndForgedParticipantsNeitherReadStateNorMoveTheArm) {
  SecureRig r(190, 47200);
  r.activate();
  r.reset_extremes();
  // Unauthenticated: no State reaches it; its Commands and ACTIVATEs reach nobody.
  std::string said = run_while_watching(r, r.intruder({"--seconds", "2"}));
  EXPECT_EQ(json_text(said, "command"), "ok") << said;  // nothing refuses it locally...
  EXPECT_EQ(json_number(said, "states"), 0) << said;    // ...and nothing answers
  // Forged: a complete folder of its own CA, the controller's name: it starts, and is not believed.
  const std::string forged = (fs::temp_directory_path() / ("rdip_rt_forged_" + std::to_string(::getpid()))).string();
  fs::remove_all(forged);
  auto made = run_command({RDIP_BIN, "security", "init", forged, "--roles", "controller"});
  ASSERT_EQ(made.exit_code, 0) << made.err;
  said = run_while_watching(r, r.intruder({"--seconds", "2", "--security", forged, "--identity", "controller"}));
  fs::remove_all(forged);
  EXPECT_EQ(json_text(said, "participant"), "ok") << said;
  EXPECT_EQ(json_number(said, "states"), 0) << said;
  EXPECT_LT(r.max_speed(), 0.05);
  EXPECT_EQ(r.max_u(), 0.0);
  EXPECT_EQ(r.last().lifecycle, rdip_rt_LIFECYCLE_ACTIVE);
  const std::string json = r.stop_bridge();
  EXPECT_EQ(json_number(json, "latency_samples"), 0) << json;  // no Command ever taken
}

TEST(RtSecurity, AnObserverReadsStateAndMayPressTheEStopButNeitherCommandsNorReleases) {
  SecureRig r(191, 47210);
  r.activate();
  r.reset_extremes();
  const std::string said = run_while_watching(r, r.intruder({"--seconds", "1.5", "--press", "--security",
                                                             rt_security_dir(), "--identity", "observer"}));
  EXPECT_EQ(json_text(said, "state"), "ok") << said;
  EXPECT_GT(json_number(said, "states"), 100) << said;
  for (const char* refused : {"command", "lifecycle", "release"})
    EXPECT_NE(json_text(said, refused).find("Not Allowed By Security"), std::string::npos) << refused << ": " << said;
  EXPECT_EQ(json_text(said, "estop"), "ok") << said;
  ASSERT_TRUE(r.until([](const auto& s) { return s.lifecycle == rdip_rt_LIFECYCLE_ESTOP; }, 2000ms));
  EXPECT_LT(r.max_speed(), 0.05);
  // Only an operator releases: the runner's identity.
  std::this_thread::sleep_for(200ms);
  ASSERT_TRUE(r.until([](const auto& s) { return s.lifecycle == rdip_rt_LIFECYCLE_ESTOP; }, 100ms));
  r.release();
  ASSERT_TRUE(r.until([](const auto& s) { return s.lifecycle == rdip_rt_LIFECYCLE_INACTIVE; }, 3000ms));
  const std::string json = r.stop_bridge();
  EXPECT_EQ(json_number(json, "latency_samples"), 0) << json;
  EXPECT_EQ(json_number(json, "estops"), 1) << json;
}

// The permitted chain, every process as its identity: runner -> controller -> bridge -> rig.
TEST(RtSecurity, ThePermittedControllerDrivesTheRigThroughAScenario) {
  use_loopback_cyclone();
  const std::string d = "192", prefix = "rt_security/192";
  SecuredRigLink link("rt_security_" + d, d, prefix, 47220, {}, {"--no-realtime", "--link-timeout-ms", "500"});
  Process& rig = link.rig;
  Process& bridge = link.bridge;
  Process controller(cat({RDIP_CONTROLLER, "--mode", "lqr", "--domain", d, "--topic-prefix", prefix}, secure_as("controller")));
  const fs::path out = fs::temp_directory_path() / ("rt_security_scenario_" + std::to_string(::getpid()));
  fs::remove_all(out);
  auto r = run_command(cat({RDIP_RUNNER, RDIP_SOURCE_DIR "/scenarios/lqr_hold_recover_ep1.yaml", "--domain", d,
                            "--topic-prefix", prefix, "--no-plot", "--out", out.string()},
                           secure_as("runner")));
  fs::remove_all(out);
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("PASS  recovers EP1 after the impulse"), std::string::npos) << r.out;
  EXPECT_EQ(controller.stop(), 0) << controller.err();
  EXPECT_EQ(bridge.stop(), 0) << bridge.err();
  EXPECT_GT(json_number(bridge.out(), "latency_samples"), 400) << bridge.out();
  EXPECT_EQ(json_number(bridge.out(), "speed_trips"), 0) << bridge.out();
  EXPECT_EQ(rig.stop(), 0);
}

// A copy of the test's folder with one file spoilt.
class SpoiltFolder {
 public:
  SpoiltFolder() : dir_((fs::temp_directory_path() / ("rdip_rt_spoilt_" + std::to_string(::getpid()))).string()) {
    fs::remove_all(dir_);
    fs::copy(rt_security_dir(), dir_, fs::copy_options::recursive);
  }
  ~SpoiltFolder() { fs::remove_all(dir_); }
  void put(const std::string& name, const std::string& text) { ASSERT_TRUE(write_text_atomically(dir_ + "/" + name, text)); }
  std::string get(const std::string& name) const {
    auto b = rdip::read_file(dir_ + "/" + name);
    return b ? std::string(b->begin(), b->end()) : "";
  }
  security::KeyPair ca() const { return {get("ca.pem"), get("ca_key.pem")}; }
  const std::string& dir() const { return dir_; }

 private:
  std::string dir_;
};

// Runs `argv` (a service that would otherwise run 1 s) and expects exit 2 with one line on stderr
// holding `says`.
void expect_refused(std::vector<std::string> argv, const std::string& says) {
  const auto r = run_command(argv);
  EXPECT_EQ(r.exit_code, 2) << says << "\n" << r.err;
  EXPECT_NE(r.err.find(says), std::string::npos) << r.err;
  EXPECT_EQ(split_lines(r.err).size(), 1u) << r.err;
}

TEST(RtSecurity, BadSecurityFilesStopEveryServiceWithOneLineNamingTheFile) {
  use_loopback_cyclone();
  const std::vector<std::string> bridge{RDIP_BRIDGE, "--no-realtime", "--duration", "1", "--domain", "193",
                                        "--rig-port", "47230", "--port", "47231", "--insecure-link"};
  expect_refused(bridge, "hardware_bridge: refusing to run without DDS-Security: give --security DIR");
  expect_refused(cat(bridge, {"--insecure", "--security", rt_security_dir()}), "give --security DIR or --insecure, not both");
  expect_refused(cat(bridge, {"--security", "/nonexistent"}), "hardware_bridge: security file /nonexistent/ca.pem: missing");
  const std::int64_t now = std::time(nullptr);
  SpoiltFolder f;
  const auto as_bridge = cat(bridge, {"--security", f.dir()});
  f.put("bridge/cert.pem", "not a certificate\n");
  expect_refused(as_bridge, "security file " + f.dir() + "/bridge/cert.pem: not a PEM certificate");
  auto expired = security::issue(f.ca(), "bridge", {now - 3 * 86400, now - 86400});
  ASSERT_TRUE(expired);
  f.put("bridge/cert.pem", expired->certificate);
  f.put("bridge/key.pem", expired->private_key);
  expect_refused(as_bridge, "security file " + f.dir() + "/bridge/cert.pem: expired on ");
  auto other = security::make_ca("rdip-ca", {now - 60, now + 86400});
  ASSERT_TRUE(other);
  auto forged = security::issue(*other, "bridge", {now - 60, now + 86400});
  ASSERT_TRUE(forged);
  f.put("bridge/cert.pem", forged->certificate);
  f.put("bridge/key.pem", forged->private_key);
  expect_refused(as_bridge, "security file " + f.dir() + "/bridge/cert.pem: not signed by the CA");
  auto wrongly = security::smime_sign(f.get("controller/permissions.xml"), *other);
  ASSERT_TRUE(wrongly);
  f.put("controller/permissions.p7s", *wrongly);
  expect_refused(cat({RDIP_CONTROLLER, "--duration", "1", "--domain", "193"}, {"--security", f.dir()}),
                 "controller: security file " + f.dir() + "/controller/permissions.p7s: its signature does not verify");
  auto g = security::grant_for("runner");
  ASSERT_TRUE(g);
  auto old = security::smime_sign(security::permissions_xml("CN=runner,O=rdip", *g, {}, {now - 3 * 86400, now - 86400}), f.ca());
  ASSERT_TRUE(old);
  f.put("runner/permissions.p7s", *old);
  expect_refused({RDIP_RUNNER, RDIP_SOURCE_DIR "/scenarios/lqr_hold_recover_ep1.yaml", "--domain", "193", "--out",
                  f.dir() + "/out", "--security", f.dir()},
                 "scenario_runner: security file " + f.dir() + "/runner/permissions.p7s: its grant expired on");
  fs::remove(f.dir() + "/governance.p7s");
  expect_refused(cat({RDIP_VIRTUAL_RIG, "--duration", "1", "--domain", "193", "--port", "47230", "--insecure-link"},
                     {"--security", f.dir()}),
                 "virtual_rig: security file " + f.dir() + "/governance.p7s: missing");
  expect_refused({RDIP_BIN, "record", "--out", f.dir() + "/rec.csv", "--duration", "1", "--domain", "193", "--security",
                  f.dir()},
                 "rdip record: security file " + f.dir() + "/governance.p7s: missing");
  expect_refused({RDIP_CONTROLLER, "--identity", "observer"}, "controller: --identity takes effect only with --security");
  EXPECT_FALSE(fs::exists(f.dir() + "/rec.csv"));
}

// Without rdip's check of the files (rt_intruder --cyclone-only), Cyclone itself refuses to join
// as an expired certificate, one of another CA, permissions signed by another CA or an expired
// grant; its reasons are in its log on stderr.
TEST(RtSecurity, CycloneItselfRefusesExpiredForgedAndWronglySignedFiles) {
  use_loopback_cyclone();
  const std::int64_t now = std::time(nullptr);
  SpoiltFolder f;
  auto other = security::make_ca("rdip-ca", {now - 60, now + 86400});
  ASSERT_TRUE(other);
  const auto join_as = [&](const std::string& role) {
    Process p({RDIP_INTRUDER, "--domain", "193", "--seconds", "0", "--cyclone-only", "--security", f.dir(), "--identity", role});
    const int code = p.wait(10);
    return std::pair{code, p.out() + p.err()};
  };
  auto [code, said] = join_as("controller");
  EXPECT_EQ(code, 0) << said;  // the folder as made joins
  auto expired = security::issue(f.ca(), "controller", {now - 3 * 86400, now - 86400});
  ASSERT_TRUE(expired);
  f.put("controller/cert.pem", expired->certificate);
  f.put("controller/key.pem", expired->private_key);
  std::tie(code, said) = join_as("controller");
  EXPECT_EQ(code, 2) << said;
  EXPECT_NE(said.find("cannot create a secure participant in domain 193"), std::string::npos) << said;
  EXPECT_NE(said.find("certificate has expired"), std::string::npos) << said;
  auto forged = security::issue(*other, "runner", {now - 60, now + 86400});
  ASSERT_TRUE(forged);
  f.put("runner/cert.pem", forged->certificate);
  f.put("runner/key.pem", forged->private_key);
  std::tie(code, said) = join_as("runner");
  EXPECT_EQ(code, 2) << said;
  EXPECT_NE(said.find("unable to get local issuer certificate"), std::string::npos) << said;
  auto wrongly = security::smime_sign(f.get("observer/permissions.xml"), *other);
  ASSERT_TRUE(wrongly);
  f.put("observer/permissions.p7s", *wrongly);
  std::tie(code, said) = join_as("observer");
  EXPECT_EQ(code, 2) << said;
  EXPECT_NE(said.find("PKCS7_verify:certificate verify error"), std::string::npos) << said;
  auto g = security::grant_for("recorder");
  ASSERT_TRUE(g);
  auto old = security::smime_sign(security::permissions_xml("CN=recorder,O=rdip", *g, {}, {now - 3 * 86400, now - 86400}), f.ca());
  ASSERT_TRUE(old);
  f.put("recorder/permissions.p7s", *old);
  std::tie(code, said) = join_as("recorder");
  EXPECT_EQ(code, 2) << said;
  EXPECT_NE(said.find("Permissions validity period expired for CN=recorder,O=rdip"), std::string::npos) << said;
}

// rdip security: init makes a folder every service accepts, refuses to overwrite it, check reports
// each role, renew rotates one; bad input is one line and exit 2, nothing made.
TEST(RtSecurity, TheSecurityCommandInitsChecksAndRenews) {
  const std::string dir = (fs::temp_directory_path() / ("rdip_rt_cli_" + std::to_string(::getpid()))).string();
  fs::remove_all(dir);
  auto r = run_command({RDIP_BIN, "security", "init", dir, "--roles", "bridge,controller-b", "--days", "10"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string ca = rdip::test::read_file(dir + "/ca.pem");
  r = run_command({RDIP_BIN, "security", "init", dir, "--roles", "runner"});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("already holds a CA"), std::string::npos) << r.err;
  EXPECT_EQ(rdip::test::read_file(dir + "/ca.pem"), ca);
  r = run_command({RDIP_BIN, "security", "check", dir});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("bridge: ok, valid until"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("controller-b: ok, valid until"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(10 days)"), std::string::npos) << r.out;
  const std::string before = rdip::test::read_file(dir + "/controller-b/cert.pem");
  r = run_command({RDIP_BIN, "security", "renew", dir, "--roles", "controller-b", "--days", "30"});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(rdip::test::read_file(dir + "/controller-b/cert.pem"), before);
  r = run_command({RDIP_BIN, "security", "check", dir, "--roles", "controller-b"});
  EXPECT_NE(r.out.find("(30 days)"), std::string::npos) << r.out;
  fs::remove(dir + "/bridge/key.pem");
  r = run_command({RDIP_BIN, "security", "check", dir});
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("rdip security: bridge: security file " + dir + "/bridge/key.pem: missing"), std::string::npos) << r.err;
  fs::remove_all(dir);
  for (const std::vector<std::string>& bad : {std::vector<std::string>{"--roles", "pilot"}, {"--roles", "bridge", "--domains", "0-231"},
                                              {"--roles", "Bridge"}, {"--roles", "bridge", "--days", "0"}}) {
    r = run_command(cat({RDIP_BIN, "security", "init", dir}, bad));
    EXPECT_EQ(r.exit_code, 2) << bad[1];
    EXPECT_EQ(split_lines(r.err).size(), 1u) << r.err;
    EXPECT_FALSE(fs::exists(dir + "/ca.pem")) << bad[1];
  }
}

}  // namespace
}  // namespace rdip::test
