// A secured training plane across hosts that multicast does not reach (issue 24, item 2), on one
// machine: network namespaces are the hosts (netns_hosts.h), the switch between them carries no
// multicast, and there is no discovery server (Fast DDS 2.9 cannot pass secured participants through
// one). The services find one another by --peers alone: H0 (buffer, learner) names H1; H1's
// worker names nobody (H0's announcements reach it); H2's worker names H0. Asserted: both
// workers' transitions reach the buffer and both act with the learner's policy, all with
// DDS-Security (rdip security init); a secured worker on H2 that names nobody is never found
// (multicast really does not carry discovery here); an unsecured worker on H2 that names H0 gets
// no policy and has none of its transitions acknowledged. Needs root: skipped, saying so, where
// the machine does not permit network namespaces. Domain 25.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include "netns_hosts.h"
#include "test_util/run_command.h"

namespace rdip {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using namespace netns;
using test::eventually;

constexpr int kDomain = 25;

// The stopped line of a worker's output: its policy version, -1 when absent.
int policy_version(const std::string& out) {
  std::smatch m;
  if (!std::regex_search(out, m, std::regex("stopped: \\d+ steps, \\d+ episodes, \\d+ batches, policy version (\\d+)")))
    return -1;
  return std::stoi(m[1]);
}

TEST(PlaneNetnsSecure, ASecuredPoolAcrossHostsWithoutMulticastFindsItselfByPeers) {
  if (::geteuid() != 0 || ip_bin().empty()) {
    std::printf("plane_netns_secure_test: SKIPPED: needs root and iproute2's ip (euid %d)\n", ::geteuid());
    GTEST_SKIP() << "needs root and ip";
  }
  const std::string dir = testing::TempDir() + "plane_netns_secure_" + std::to_string(::getpid());
  fs::remove_all(dir);
  fs::create_directories(dir + "/run");
  const std::string sec = dir + "/security";
  const auto made = run_command({RDIP_BIN, "security", "init", sec, "--roles", "training"});
  ASSERT_EQ(made.exit_code, 0) << made.err;
  {
    Hosts hosts;  // destroyed after every Child below
    if (const std::string why = hosts.setup(); !why.empty()) {
      std::printf("plane_netns_secure_test: SKIPPED: this machine does not permit network namespaces here: %s\n",
                  why.c_str());
      GTEST_SKIP() << "network namespaces not permitted: " << why;
    }
    // No multicast between the hosts (probed on this machine: a datagram to 239.255.0.1 from one
    // host reaches another through the switch, and does not once its ports stop flooding it).
    ASSERT_EQ(hosts.block_multicast(), "");
    const auto bus = [&](const std::string& identity, const std::string& peers) {
      std::vector<std::string> b = {"--domain", std::to_string(kDomain), "--participant-profile", "rdip_participant_network"};
      if (!identity.empty()) b.insert(b.end(), {"--security", sec, "--identity", identity});
      if (!peers.empty()) b.insert(b.end(), {"--peers", peers});
      return b;
    };
    const auto with = [](std::vector<std::string> v, const std::vector<std::string>& more) {
      v.insert(v.end(), more.begin(), more.end());
      return v;
    };
    const std::string h1 = Hosts::address(1), h0 = Hosts::address(0);
    Child buffer(hosts.host(0),
                 with({RDIP_BUFFER, "--capacity", "20000", "--min-size", "500", "--samples-per-insert", "32", "--tolerance",
                       "8704", "--stats-every", "0.5"},
                      bus("buffer", h1)),
                 dir + "/buffer.out");
    Child learner(hosts.host(0),
                  with({RDIP_LEARNER, "--run-dir", dir + "/run", "--batch", "32", "--actor-hidden", "32,32", "--critic-hidden",
                        "32,32", "--publish-every", "20", "--metrics-every", "0.5", "--checkpoint-every", "1000"},
                       bus("learner", h1)),
                  dir + "/learner.out");
    const auto worker = [&](int k, const std::string& identity, const std::string& peers) {
      return with({RDIP_WORKER, "--index", std::to_string(k), "--envs", "4", "--actor-hidden", "32,32", "--episode-steps",
                   "100", "--publish-batch", "64", "--cvode-fraction", "0", "--stats-every", "0.5"},
                  bus(identity, peers));
    };
    Child w1(hosts.host(1), worker(1, "worker", ""), dir + "/worker1.out");
    Child w2(hosts.host(2), worker(2, "worker", h0), dir + "/worker2.out");
    Child lonely(hosts.host(2), worker(3, "worker", ""), dir + "/worker3.out");
    Child outsider(hosts.host(2), worker(4, "", h0), dir + "/worker4.out");
    auto logs = [&] {
      return "\n--- buffer\n" + buffer.output() + "\n--- learner\n" + learner.output() + "\n--- worker 1 (H1)\n" +
             w1.output() + "\n--- worker 2 (H2)\n" + w2.output() + "\n--- worker 3 (H2, no peers)\n" + lonely.output() +
             "\n--- worker 4 (H2, no security)\n" + outsider.output();
    };
    for (Child* c : {&buffer, &learner, &w1, &w2, &lonely, &outsider}) ASSERT_GT(c->pid(), 0);

    const std::vector<std::string> watch = bus("monitor", h1);
    Snapshot s;
    std::string raw;
    const bool flowing = eventually([&] {
      s = monitor_once(RDIP_BIN, hosts.host(0), watch, &raw);
      return get(s, "worker/sim_worker/1", "steps") >= 1000 && get(s, "worker/sim_worker/2", "steps") >= 1000 &&
             buffer_inserted(s) >= 2000 && learner_updates(s) > 0 && get(s, "worker/sim_worker/1", "policy_version") >= 1 &&
             get(s, "worker/sim_worker/2", "policy_version") >= 1;
    }, 120s);
    ASSERT_TRUE(flowing) << "last monitor view:\n" << raw << logs();
    EXPECT_EQ(get(s, "worker/sim_worker/3", "steps"), -1) << "a worker that names no peer was found: " << raw;
    std::printf("plane_netns_secure_test: secured, by peers: worker 1 %.0f steps, worker 2 %.0f steps, buffer %.0f "
                "inserted, learner %.0f updates\n",
                get(s, "worker/sim_worker/1", "steps"), get(s, "worker/sim_worker/2", "steps"), buffer_inserted(s),
                learner_updates(s));

    // Workers first, as the launcher stops them; the two that were never let in got no policy.
    EXPECT_EQ(outsider.stop(30s), 0) << outsider.output();
    EXPECT_EQ(lonely.stop(30s), 0) << lonely.output();
    EXPECT_EQ(policy_version(outsider.output()), 0) << logs();
    EXPECT_EQ(policy_version(lonely.output()), 0) << logs();
    EXPECT_TRUE(std::regex_search(outsider.output(), std::regex("sent 0 transitions|were not acknowledged")))
        << outsider.output();
    EXPECT_EQ(w1.stop(30s), 0) << w1.output();
    EXPECT_EQ(w2.stop(30s), 0) << w2.output();
    EXPECT_GE(policy_version(w1.output()), 1) << w1.output();
    EXPECT_GE(policy_version(w2.output()), 1) << w2.output();
    EXPECT_EQ(learner.stop(60s), 0) << learner.output();
    EXPECT_EQ(buffer.stop(60s), 0) << buffer.output();
  }
  if (!testing::Test::HasFailure()) fs::remove_all(dir);  // kept, with every process's output, when it failed
}

}  // namespace
}  // namespace rdip
