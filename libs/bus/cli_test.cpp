// bus/cli.h: bus_argv writes exactly what add_bus_options reads back, for the defaults and for
// options that differ in every field; a launcher's options are the services' less --identity,
// with absolute paths; a resume takes only the options given.
#include "bus/cli.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include "test_util/parse_refused.h"

namespace rdip::bus {
namespace {

namespace fs = std::filesystem;

BusOptions parsed(const std::vector<std::string>& argv, const std::string& identity = "worker") {
  BusOptions o;
  CLI::App app;
  add_bus_options(app, o, identity);
  std::vector<std::string> reversed(argv.rbegin(), argv.rend());  // CLI11 parses a reversed vector
  app.parse(reversed);
  return o;
}

void expect_same(const BusOptions& got, const BusOptions& want) {
  EXPECT_EQ(got.domain_id, want.domain_id);
  EXPECT_EQ(got.profiles_file, want.profiles_file);
  EXPECT_EQ(got.participant_profile, want.participant_profile);
  EXPECT_EQ(got.discovery_server, want.discovery_server);
  EXPECT_EQ(got.peers, want.peers);
  EXPECT_EQ(got.security_dir, want.security_dir);
  EXPECT_EQ(got.identity, want.identity);
}

TEST(BusCli, TheArgvIsReadBackFieldByField) {
  BusOptions d;
  d.identity = "worker";
  expect_same(parsed(bus_argv(d)), d);
  EXPECT_EQ(bus_argv(d), (std::vector<std::string>{"--domain", "0"}));
  BusOptions o;
  o.domain_id = 117;
  o.profiles_file = RDIP_SOURCE_DIR "/deploy/qos/rdip_fastdds_profiles.xml";
  o.participant_profile = "rdip_participant_network";
  o.discovery_server = "10.1.2.3:11811";
  o.peers = {"10.1.2.4", "10.1.2.5:7412"};
  o.security_dir = fs::temp_directory_path().string();  // add_bus_options checks that it exists
  o.identity = "learner";
  expect_same(parsed(bus_argv(o), "buffer"), o);
}

TEST(BusCli, ALauncherTakesTheSameOptionsButIdentityWithAbsolutePaths) {
  BusOptions o;
  CLI::App app;
  const std::vector<CLI::Option*> declared = add_launch_bus_options(app, o, "With --workers: ");
  ASSERT_EQ(declared.size(), 6u);
  for (const char* name : {"--domain", "--qos-file", "--participant-profile", "--discovery-server", "--peers", "--security"})
    EXPECT_NE(app.get_option_no_throw(name), nullptr) << name;
  EXPECT_EQ(app.get_option_no_throw("--identity"), nullptr);
  const fs::path here = fs::current_path();
  fs::current_path(RDIP_SOURCE_DIR);
  std::vector<std::string> argv = {"--security", "sec", "--qos-file", "deploy/qos/rdip_fastdds_profiles.xml", "--domain", "9",
                                   "--peers", "10.0.0.7,10.0.0.8"};
  std::reverse(argv.begin(), argv.end());
  app.parse(argv);
  fs::current_path(here);
  EXPECT_EQ(o.security_dir, RDIP_SOURCE_DIR "/sec");
  EXPECT_EQ(o.profiles_file, RDIP_SOURCE_DIR "/deploy/qos/rdip_fastdds_profiles.xml");
  EXPECT_EQ(o.domain_id, 9);
  // A resume: what was given replaces the saved, the rest stays.
  BusOptions saved;
  saved.domain_id = 3, saved.discovery_server = "10.0.0.1:11811", saved.participant_profile = "mine";
  take_given(declared, o, saved);
  EXPECT_EQ(saved.domain_id, 9);
  EXPECT_EQ(saved.security_dir, o.security_dir);
  EXPECT_EQ(saved.profiles_file, o.profiles_file);
  EXPECT_EQ(saved.discovery_server, "10.0.0.1:11811");
  EXPECT_EQ(saved.peers, (std::vector<std::string>{"10.0.0.7", "10.0.0.8"}));
  EXPECT_EQ(saved.participant_profile, "mine");
}

TEST(BusCli, ABadValueNamesTheFlag) {
  rdip::test::expect_parse_refused([](const std::vector<std::string>& argv) { parsed(argv); }, {
                                {{"--domain", "233"}, "--domain"},
                                {{"--discovery-server", "host"}, "--discovery-server: must be IPV4:PORT"},
                                {{"--peers", "10.0.0.1,lab-host"}, "--peers: must be IPV4 or IPV4:PORT, got 'lab-host'"},
                                {{"--peers", "10.0.0.1:0"}, "--peers: must be IPV4 or IPV4:PORT"},
                                {{"--identity", "worker"}, "--identity requires --security"}});
}

}  // namespace
}  // namespace rdip::bus
