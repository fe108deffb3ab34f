#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <ctime>
#include <filesystem>
#include <map>

#include "core/binary_io.h"
#include "security/files.h"
#include "security/pki.h"

namespace rdip::security {
namespace {

namespace fs = std::filesystem;
constexpr std::int64_t kDay = 86400;

std::string text(const std::string& path) {
  auto b = read_file(path);
  EXPECT_TRUE(b) << b.message();
  return b ? std::string(b->begin(), b->end()) : "";
}
void put(const std::string& path, const std::string& t) { ASSERT_TRUE(write_text_atomically(path, t)); }

class SecurityFolder : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = (fs::temp_directory_path() / ("rdip-security-test-" + std::to_string(::getpid()))).string();
    fs::remove_all(dir_);
    InitOptions o;
    o.roles = {"bridge", "controller", "observer"};
    ASSERT_TRUE(init_folder(dir_, o, now_).ok());
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string message(const std::string& role) {
    Status st = SecurityFiles::in_folder(dir_, role).check(now_);
    return st ? "" : st.message();
  }
  std::string dir_;
  std::int64_t now_ = std::time(nullptr);
};

TEST_F(SecurityFolder, EveryRoleItMadeChecks) {
  for (const char* r : {"bridge", "controller", "observer"}) EXPECT_EQ(message(r), "") << r;
  EXPECT_EQ(fs::status(dir_ + "/ca_key.pem").permissions() & fs::perms::others_read, fs::perms::none);
  EXPECT_EQ(fs::status(dir_ + "/bridge/key.pem").permissions() & fs::perms::group_read, fs::perms::none);
  const std::string p = text(dir_ + "/controller/permissions.xml");
  EXPECT_NE(p.find("<subject_name>CN=controller,O=rdip</subject_name>"), std::string::npos) << p;
  EXPECT_NE(p.find("<publish><topics>\n          <topic>*/command</topic>"), std::string::npos) << p;
  EXPECT_EQ(text(dir_ + "/observer/permissions.xml").find("<publish><topics>\n          <topic>*/command"), std::string::npos);
  // The signed document carries the XML in clear text; verify_smime gives it back (in S/MIME's
  // canonical form: CRLF line ends).
  auto got = verify_smime(text(dir_ + "/controller/permissions.p7s"), text(dir_ + "/ca.pem"));
  ASSERT_TRUE(got) << got.message();
  std::erase(*got, '\r');
  EXPECT_EQ(*got, p);
}

TEST_F(SecurityFolder, ARefusedFileIsNamedWithTheReason) {
  EXPECT_NE(message("nobody").find("security file " + dir_ + "/nobody/cert.pem: missing"), std::string::npos) << message("nobody");
  put(dir_ + "/bridge/key.pem", "not a key");
  EXPECT_NE(message("bridge").find("bridge/key.pem: not a PEM private key"), std::string::npos) << message("bridge");
  put(dir_ + "/bridge/key.pem", text(dir_ + "/controller/key.pem"));
  EXPECT_NE(message("bridge").find("does not belong to the certificate"), std::string::npos) << message("bridge");
  put(dir_ + "/governance.p7s", text(dir_ + "/governance.xml"));
  EXPECT_NE(message("observer").find("governance.p7s: not an S/MIME signed document"), std::string::npos)
      << message("observer");
}

TEST_F(SecurityFolder, ForgedExpiredAndWronglySignedAreRefused) {
  auto other = make_ca("rdip-ca", {now_ - 60, now_ + kDay});
  ASSERT_TRUE(other);
  const KeyPair ca{text(dir_ + "/ca.pem"), text(dir_ + "/ca_key.pem")};
  // A certificate with the controller's name from another CA: forged.
  auto forged = issue(*other, "controller", {now_ - 60, now_ + kDay});
  ASSERT_TRUE(forged);
  put(dir_ + "/controller/cert.pem", forged->certificate);
  put(dir_ + "/controller/key.pem", forged->private_key);
  EXPECT_NE(message("controller").find("controller/cert.pem: not signed by the CA"), std::string::npos)
      << message("controller");
  // Issued by the right CA, expired yesterday.
  auto expired = issue(ca, "controller", {now_ - 3 * kDay, now_ - kDay});
  ASSERT_TRUE(expired);
  put(dir_ + "/controller/cert.pem", expired->certificate);
  put(dir_ + "/controller/key.pem", expired->private_key);
  EXPECT_NE(message("controller").find("controller/cert.pem: expired on "), std::string::npos) << message("controller");
  // Permissions signed by another CA, then a signed document changed after signing.
  auto wrong = smime_sign(text(dir_ + "/observer/permissions.xml"), *other);
  ASSERT_TRUE(wrong);
  put(dir_ + "/observer/permissions.p7s", *wrong);
  EXPECT_NE(message("observer").find("observer/permissions.p7s: its signature does not verify"), std::string::npos)
      << message("observer");
  std::string edited = text(dir_ + "/bridge/permissions.p7s");
  edited.replace(edited.find("<default>DENY"), 13, "<default>ALLOW");
  put(dir_ + "/bridge/permissions.p7s", edited);
  EXPECT_NE(message("bridge").find("bridge/permissions.p7s: its signature does not verify"), std::string::npos)
      << message("bridge");
}

TEST_F(SecurityFolder, PermissionsOutOfTheirValidityAreRefused) {
  // Checked at a time after the roles' year: the certificates have expired first.
  EXPECT_NE(SecurityFiles::in_folder(dir_, "bridge").check(now_ + 400 * kDay).message().find("expired on"),
            std::string::npos);
  auto g = grant_for("bridge");
  ASSERT_TRUE(g);
  const KeyPair ca{text(dir_ + "/ca.pem"), text(dir_ + "/ca_key.pem")};
  auto old = smime_sign(permissions_xml("CN=bridge,O=rdip", *g, {}, {now_ - 3 * kDay, now_ - kDay}), ca);
  ASSERT_TRUE(old);
  put(dir_ + "/bridge/permissions.p7s", *old);
  EXPECT_NE(message("bridge").find("bridge/permissions.p7s: its grant expired on"), std::string::npos) << message("bridge");
  auto other = smime_sign(permissions_xml("CN=controller,O=rdip", *g, {}, {now_ - 60, now_ + kDay}), ca);
  ASSERT_TRUE(other);
  put(dir_ + "/bridge/permissions.p7s", *other);
  EXPECT_NE(message("bridge").find("it has no grant for CN=bridge,O=rdip"), std::string::npos) << message("bridge");
}

TEST_F(SecurityFolder, InitNeverOverwritesACaAndRenewRotatesARole) {
  InitOptions o;
  o.roles = {"runner"};
  const std::string ca = text(dir_ + "/ca.pem");
  EXPECT_NE(init_folder(dir_, o, now_).message().find("already holds a CA"), std::string::npos);
  EXPECT_EQ(text(dir_ + "/ca.pem"), ca);
  const std::string before = text(dir_ + "/controller/cert.pem");
  ASSERT_TRUE(renew_roles(dir_, {"controller", "runner"}, 30, {}, now_).ok());
  EXPECT_NE(text(dir_ + "/controller/cert.pem"), before);
  EXPECT_EQ(message("controller"), "");
  EXPECT_EQ(message("runner"), "");
  auto v = certificate_validity(text(dir_ + "/runner/cert.pem"));
  ASSERT_TRUE(v);
  EXPECT_NEAR(static_cast<double>(v->not_after - now_), 30.0 * kDay, 5.0);
}

TEST(Roles, KindsAndSuffixesAreKnownOthersNamed) {
  auto g = grant_for("controller-b");
  ASSERT_TRUE(g);
  EXPECT_EQ(g->kind, "controller");
  EXPECT_NE(grant_for("pilot").message().find(
                "no known kind (bridge, controller, runner, recorder, observer, rig, worker, buffer, learner, monitor)"),
            std::string::npos);
  EXPECT_FALSE(grant_for("Bridge"));
  EXPECT_FALSE(grant_for("bridge/x"));
  // Only a controller (and the recorder's excitation) writes Command; any role presses the E-stop;
  // only the operators release it.
  for (const auto& k : role_kinds()) {
    if (k.plane != Plane::kRealtime) continue;
    auto r = grant_for(k.kind);
    ASSERT_TRUE(r);
    const auto has = [](const std::vector<std::string>& v, const char* t) { return std::find(v.begin(), v.end(), t) != v.end(); };
    EXPECT_EQ(has(r->publish, "command"), k.kind == "controller" || k.kind == "recorder") << k.kind;
    EXPECT_EQ(has(r->publish, "estop_release"), k.kind == "runner" || k.kind == "recorder") << k.kind;
    EXPECT_EQ(has(r->publish, "lifecycle"), k.kind == "runner" || k.kind == "recorder") << k.kind;
    EXPECT_TRUE(has(r->publish, "estop")) << k.kind;
    EXPECT_TRUE(has(r->subscribe, "state")) << k.kind;
  }
}

// The training plane (libs/bus/plane.h): workers publish transitions and read policies; the
// buffer reads transitions and serves samples; the learner reads samples and publishes policies
// and metrics; the monitor reads metrics only. Each topic has one kind of reader, and no training
// role touches the real-time plane (no E-stop, no State). That every topic of libs/bus/plane.h
// has a grant: libs/bus/bus_test.cpp.
TEST(Roles, TrainingPlaneGrants) {
  const auto has = [](const std::vector<std::string>& v, const std::string& t) { return std::find(v.begin(), v.end(), t) != v.end(); };
  std::map<std::string, std::vector<std::string>> publishers, subscribers;
  for (const auto& k : role_kinds()) {
    if (k.plane != Plane::kTraining) continue;
    auto r = grant_for(k.kind + "-1");
    ASSERT_TRUE(r) << r.message();
    EXPECT_FALSE(has(r->publish, "estop") || has(r->subscribe, "state") || has(r->subscribe, "estop")) << k.kind;
    for (const auto& t : r->publish) publishers[t].push_back(k.kind);
    for (const auto& t : r->subscribe) subscribers[t].push_back(k.kind);
  }
  using V = std::vector<std::string>;
  EXPECT_EQ(publishers["transitions"], V{"worker"});
  EXPECT_EQ(subscribers["transitions"], V{"buffer"});
  EXPECT_EQ(publishers["policy"], V{"learner"});
  EXPECT_EQ(subscribers["policy"], V{"worker"});
  EXPECT_EQ(publishers["sample_batch"], V{"buffer"});
  EXPECT_EQ(subscribers["sample_batch"], V{"learner"});
  EXPECT_EQ(publishers["learner_metrics"], V{"learner"});
  EXPECT_EQ(subscribers["learner_metrics"], V{"monitor"});
  EXPECT_EQ(publishers["health"], (V{"worker", "buffer", "learner"}));
  for (const auto& [topic, who] : subscribers) EXPECT_EQ(who.size(), 1u) << topic;  // one reader kind each
  EXPECT_EQ(publishers.count("worker_stats") + publishers.count("buffer_stats"), 2u);
  // The permissions document names them under "*/" as the real-time plane's.
  auto w = grant_for("worker");
  ASSERT_TRUE(w);
  const std::string xml = permissions_xml("CN=worker,O=rdip", *w, {}, {0, 1});
  EXPECT_NE(xml.find("<publish><topics>\n          <topic>*/transitions</topic>"), std::string::npos) << xml;
  EXPECT_EQ(xml.find("estop"), std::string::npos) << xml;
}

TEST(Roles, GroupsExpand) {
  using V = std::vector<std::string>;
  EXPECT_EQ(expand_roles({"training"}), (V{"worker", "buffer", "learner", "monitor"}));
  EXPECT_EQ(expand_roles({"realtime"}), (V{"bridge", "controller", "runner", "recorder", "observer", "rig"}));
  EXPECT_EQ(expand_roles({}).size(), 10u);
  EXPECT_EQ(expand_roles({"all", "worker-2", "learner"}).size(), 11u);  // duplicates once
  EXPECT_EQ(expand_roles({"controller-b", "pilot"}), (V{"controller-b", "pilot"}));  // unknown ones refused later
}

}  // namespace
}  // namespace rdip::security
