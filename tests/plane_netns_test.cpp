// The training plane across hosts (issue 4), on one machine: network namespaces are the hosts.
// H0 runs the Fast DDS discovery server, the replay buffer and the learner; H1 and H2 run one
// sim_worker each; every process joins through the discovery server with the network participant
// profile. The hosts are linked by veth pairs to a Linux bridge in a fourth ("switch") namespace,
// 10.250.0.1 (H0), .2 (H1), .3 (H2) on 10.250.0.0/24; nothing else is reachable from them, and
// the services use UDP only (deploy/qos; shared memory would not cross namespaces either), so
// the plane's traffic really goes over the veth links. Asserted: transitions of both worker hosts
// reach the buffer and the learner updates; while H1's link is down the learner keeps updating on
// H2's data and nothing new of H1 is heard; once it is up again H1's worker contributes again;
// then H2's link is down for 26 s, past Fast DDS's 20 s participant lease, and its worker rejoins
// and contributes. Nothing is left behind: namespaces deleted and processes ended (also when the
// test fails), the services use no Fast DDS shared memory, and none is left in /dev/shm.
// Needs root (CAP_SYS_ADMIN and CAP_NET_ADMIN for `ip netns add` and veth): where the machine does
// not allow it, the test says so on one line and is skipped. Domain 23.
#include <gtest/gtest.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <thread>

#include "netns_hosts.h"
#include "test_util/fastdds_shm.h"
#include "test_util/run_command.h"

namespace rdip {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using namespace netns;
using test::eventually;
using test::read_file;
using test::run_command;

constexpr int kDomain = 23;
const std::string kServer = "10.250.0.1";
const std::string kServerPort = kServer + ":11811";

std::vector<std::string> bus_args() {
  return {"--domain", std::to_string(kDomain), "--participant-profile", "rdip_participant_network", "--discovery-server",
          kServerPort};
}

const std::string kW1 = "worker/sim_worker/1";  // on H1
const std::string kW2 = "worker/sim_worker/2";  // on H2

TEST(PlaneNetns, PoolSurvivesAWorkerHostLinkGoingDownAndUp) {
  if (::geteuid() != 0) {
    std::printf("plane_netns_test: SKIPPED: needs root to create network namespaces (euid %d)\n", ::geteuid());
    GTEST_SKIP() << "needs root to create network namespaces";
  }
  const std::string server_bin = find_program({"/usr/bin/fast-discovery-server", "/usr/local/bin/fast-discovery-server"});
  if (ip_bin().empty() || server_bin.empty()) {
    std::printf("plane_netns_test: SKIPPED: needs iproute2's ip and fast-discovery-server (fastdds-tools)\n");
    GTEST_SKIP() << "needs ip and fast-discovery-server";
  }
  const std::string dir = testing::TempDir() + "plane_netns_" + std::to_string(::getpid());
  std::set<std::string> ours;  // Fast DDS files in /dev/shm that this test's processes used
  const auto t0 = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  {
    Hosts hosts;  // destroyed after every Child below
    if (const std::string why = hosts.setup(); !why.empty()) {
      std::printf("plane_netns_test: SKIPPED: this machine does not permit network namespaces here: %s\n", why.c_str());
      GTEST_SKIP() << "network namespaces not permitted: " << why;
    }
    fs::remove_all(dir);
    fs::create_directories(dir + "/run");
    const std::string& h0 = hosts.host(0);
    const auto B = bus_args();
    auto with_bus = [&](std::vector<std::string> v) {
      v.insert(v.end(), B.begin(), B.end());
      return v;
    };
    // Small networks and batches: the run is about the links, not the learning.
    Child server(h0, {server_bin, "-i", "0", "-l", kServer, "-p", "11811"}, dir + "/server.out", SIGINT);
    Child buffer(h0, with_bus({RDIP_BUFFER, "--capacity", "20000", "--min-size", "500", "--samples-per-insert", "32",
                               "--tolerance", "8704", "--snapshot", dir + "/run/buffer.snapshot", "--snapshot-every",
                               "1000", "--stats-every", "0.5"}),
                 dir + "/buffer.out");
    Child learner(h0, with_bus({RDIP_LEARNER, "--run-dir", dir + "/run", "--batch", "32", "--actor-hidden", "32,32",
                                "--critic-hidden", "32,32", "--publish-every", "20", "--metrics-every", "0.5",
                                "--checkpoint-every", "1000"}),
                  dir + "/learner.out");
    auto worker = [&](int k) {
      return with_bus({RDIP_WORKER, "--index", std::to_string(k), "--envs", "4", "--actor-hidden", "32,32",
                       "--episode-steps", "100", "--publish-batch", "64", "--cvode-fraction", "0", "--stats-every", "0.5"});
    };
    Child w1(hosts.host(1), worker(1), dir + "/worker1.out");
    Child w2(hosts.host(2), worker(2), dir + "/worker2.out");
    auto logs = [&] {
      return "\n--- server\n" + server.output() + "\n--- buffer\n" + buffer.output() + "\n--- learner\n" +
             learner.output() + "\n--- worker 1 (H1)\n" + w1.output() + "\n--- worker 2 (H2)\n" + w2.output();
    };
    for (Child* c : {&server, &buffer, &learner, &w1, &w2}) ASSERT_GT(c->pid(), 0);

    // 1. Both worker hosts feed the buffer, the learner updates and its policy reaches both.
    Snapshot s;
    std::string raw;
    const bool flowing = eventually([&] {
      s = monitor_once(RDIP_BIN, h0, bus_args(), &raw);
      return get(s, kW1, "steps") >= 1000 && get(s, kW2, "steps") >= 1000 && buffer_inserted(s) >= 2000 &&
             learner_updates(s) > 0 && get(s, kW1, "policy_version") >= 1 && get(s, kW2, "policy_version") >= 1;
    }, 90s);
    ASSERT_TRUE(flowing) << "last monitor view:\n" << raw << logs();
    std::printf("plane_netns_test: flowing at %.1f s: worker 1 %.0f steps, worker 2 %.0f steps, buffer %.0f inserted, "
                "learner %.0f updates\n", elapsed(), get(s, kW1, "steps"), get(s, kW2, "steps"), buffer_inserted(s),
                learner_updates(s));

    // What this test's processes hold in /dev/shm: all of it must go. The services hold none (the
    // network profile has no shared-memory transport, deploy/qos); the discovery server, with
    // Fast DDS's default transports, may.
    std::set<std::string> services_shm;
    auto note_shm = [&] {
      for (Child* c : {&server, &buffer, &learner, &w1, &w2})
        if (c->running())
          for (const auto& f : test::fastdds_shm_mapped_by(c->pid())) {
            ours.insert(f);
            if (c != &server) services_shm.insert(f);
          }
    };
    note_shm();

    // 2. H1's link goes down: the learner goes on with H2's data; nothing new of H1 arrives.
    ASSERT_TRUE(hosts.set_link(1, false));
    const auto down_at = std::chrono::steady_clock::now();
    std::this_thread::sleep_for(1s);  // what was in flight has landed
    const double updates_down = learner_updates(s), w2_down = get(s, kW2, "steps");
    std::vector<double> w1_seen_down;
    Snapshot d;
    const bool went_on = eventually([&] {
      d = monitor_once(RDIP_BIN, h0, bus_args(), &raw);
      w1_seen_down.push_back(get(d, kW1, "steps"));
      return learner_updates(d) > updates_down + 50 && get(d, kW2, "steps") > w2_down + 500 &&
             std::chrono::steady_clock::now() - down_at >= 6s;
    }, 30s);
    EXPECT_TRUE(went_on) << "with H1 down, last monitor view:\n" << raw << logs();
    // A monitor started in H0 now can hear worker 1 only over H1's link (no shared memory across
    // namespaces): it must not hear it at all.
    int w1_heard = 0;
    for (double v : w1_seen_down) w1_heard += v >= 0;
    EXPECT_EQ(w1_heard, 0) << "worker 1 heard with its link down: the traffic does not only go over veth";
    std::printf("plane_netns_test: H1 down for %.1f s: learner %.0f -> %.0f updates, worker 2 %.0f -> %.0f steps, "
                "worker 1 heard in %d of %zu monitor views\n",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - down_at).count(), updates_down,
                learner_updates(d), w2_down, get(d, kW2, "steps"), w1_heard, w1_seen_down.size());

    // 3. H1's link comes back: its worker is heard again, then contributes again: its steps go on by
    // more than its transitions writer can hold unacknowledged (4 batches of 64), so the buffer
    // takes its transitions; the buffer and the learner go on too.
    ASSERT_TRUE(hosts.set_link(1, true));
    const auto up_at = std::chrono::steady_clock::now();
    const double inserted_up = buffer_inserted(d), updates_up = learner_updates(d);
    double w1_heard_again = -1, heard_after = 0;
    Snapshot u;
    const bool resumed = eventually([&] {
      u = monitor_once(RDIP_BIN, h0, bus_args(), &raw);
      if (w1_heard_again < 0) {
        w1_heard_again = get(u, kW1, "steps");
        heard_after = std::chrono::duration<double>(std::chrono::steady_clock::now() - up_at).count();
        return false;
      }
      return get(u, kW1, "steps") > w1_heard_again + 500 && buffer_inserted(u) > inserted_up + 1000 &&
             learner_updates(u) > updates_up;
    }, 45s);
    EXPECT_TRUE(resumed) << "after H1 came back, last monitor view:\n" << raw << logs();
    if (w1_heard_again < 0)
      std::printf("plane_netns_test: H1 up: worker 1 not heard again within %.1f s\n",
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - up_at).count());
    else
      std::printf("plane_netns_test: H1 up: worker 1 heard again after %.1f s at %.0f steps, %.0f steps after %.1f s; "
                  "buffer %.0f inserted, learner %.0f updates\n", heard_after, w1_heard_again, get(u, kW1, "steps"),
                  std::chrono::duration<double>(std::chrono::steady_clock::now() - up_at).count(), buffer_inserted(u),
                  learner_updates(u));
    // 3b. H2's link down for longer than Fast DDS's participant lease (20 s): the server and the
    // buffer drop H2's participant; when the link is back, worker 2 rediscovers and contributes.
    ASSERT_TRUE(hosts.set_link(2, false));
    const auto long_down_at = std::chrono::steady_clock::now();
    std::this_thread::sleep_for(26s);
    const double w1_before_up = get(monitor_once(RDIP_BIN, h0, bus_args(), &raw), kW1, "steps");
    ASSERT_TRUE(hosts.set_link(2, true));
    const auto long_up_at = std::chrono::steady_clock::now();
    const double inserted_long = buffer_inserted(monitor_once(RDIP_BIN, h0, bus_args(), &raw));
    double w2_heard = -1, w2_heard_after = 0;
    Snapshot l;
    const bool rejoined = eventually([&] {
      l = monitor_once(RDIP_BIN, h0, bus_args(), &raw);
      if (w2_heard < 0) {
        w2_heard = get(l, kW2, "steps");
        w2_heard_after = std::chrono::duration<double>(std::chrono::steady_clock::now() - long_up_at).count();
        return false;
      }
      return get(l, kW2, "steps") > w2_heard + 500 && buffer_inserted(l) > inserted_long + 1000;
    }, 60s);
    EXPECT_TRUE(rejoined) << "after H2's 26 s outage, last monitor view:\n" << raw << logs();
    EXPECT_GT(get(l, kW1, "steps"), w1_before_up) << "worker 1 stopped during H2's outage";
    std::printf("plane_netns_test: H2 down %.1f s (past the 20 s lease), up: worker 2 heard again after %.1f s at "
                "%.0f steps, %.0f after %.1f s\n",
                std::chrono::duration<double>(long_up_at - long_down_at).count(), w2_heard_after, w2_heard,
                get(l, kW2, "steps"), std::chrono::duration<double>(std::chrono::steady_clock::now() - long_up_at).count());

    for (Child* c : {&server, &buffer, &learner, &w1, &w2}) EXPECT_TRUE(c->running()) << logs();

    note_shm();
    std::string held;
    for (const auto& f : services_shm) held += " " + f;
    EXPECT_TRUE(services_shm.empty()) << "the services hold Fast DDS shared memory:" << held;
    // The scan itself works: the discovery server, with Fast DDS's default transports, maps some.
    EXPECT_FALSE(ours.empty()) << "no Fast DDS shared memory seen even in the discovery server's maps";

    // 4. Clean shutdown, workers first (as the launcher does), then learner, buffer, server.
    EXPECT_EQ(w1.stop(30s), 0) << w1.output();
    EXPECT_EQ(w2.stop(30s), 0) << w2.output();
    EXPECT_EQ(learner.stop(60s), 0) << learner.output();
    EXPECT_EQ(buffer.stop(60s), 0) << buffer.output();
    EXPECT_EQ(server.stop(20s), 0) << server.output();
  }
  // The namespaces are gone, and nothing of Fast DDS is left in /dev/shm.
  const auto left = ip({"netns", "list"}).out;
  EXPECT_EQ(left.find(kPrefix + std::to_string(::getpid()) + "-"), std::string::npos) << left;
  // Files of other processes (tests running beside this one) are not looked at; a file still
  // mapped by a live process is not left behind.
  for (const auto& f : test::fastdds_port_files(kDomain)) ours.insert(f);
  std::vector<std::string> leftovers;
  eventually([&] {
    leftovers.clear();
    for (const auto& f : ours)
      if (fs::exists("/dev/shm/" + f) && !mapped_by_a_process(f)) leftovers.push_back(f);
    return leftovers.empty();
  }, 5s);
  for (const auto& f : leftovers) {
    ADD_FAILURE() << "left in /dev/shm: " << f;
    std::error_code ec;
    fs::remove("/dev/shm/" + f, ec);  // reported; the machine is left clean all the same
  }
  if (!testing::Test::HasFailure()) fs::remove_all(dir);  // kept, with every process's output, when it failed
  std::printf("plane_netns_test: done in %.1f s; %zu Fast DDS files in /dev/shm used, %zu left\n", elapsed(), ours.size(),
              leftovers.size());
}

}  // namespace
}  // namespace rdip
