// rt_stalled_reader: a subscriber of the bridge's State and BridgeStats that never takes, for
// rt_write_stall_test: it joins (insecure, or as an identity of a --security folder), creates a
// State reader with a deep history (qos::state_all) and a reliable BridgeStats reader, prints
// "matched" once both see the bridge's writers, and then sleeps for --seconds without taking a
// sample. The test stops it (SIGSTOP) so that it acknowledges nothing either: the slowest reader
// a writer can have. Exit 0 when it ran, 2 when it could not join or make its readers, 3 when it
// saw no writer within 60 s.
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <string>
#include <thread>

#include "cyclone/rt_topics.h"

int main(int argc, char** argv) {
  using namespace rdip;
  using namespace std::chrono_literals;
  CLI::App app{"Subscribes to State and BridgeStats and never takes", "rt_stalled_reader"};
  int domain = 0;
  std::string prefix = "rdip/rt", dir, identity;
  double seconds = 10;
  app.add_option("--domain", domain)->required();
  app.add_option("--topic-prefix", prefix);
  app.add_option("--security", dir);
  app.add_option("--identity", identity);
  app.add_option("--seconds", seconds);
  CLI11_PARSE(app, argc, argv);
  std::optional<security::SecurityFiles> files;
  if (!dir.empty()) files = security::SecurityFiles::in_folder(dir, identity);
  auto p = cyclone::Participant::create(domain, files);
  if (!p) return std::fprintf(stderr, "rt_stalled_reader: %s\n", p.message().c_str()), 2;
  const cyclone::RtTopicNames n{prefix};
  auto ts = cyclone::Topic::create(*p, &rdip_rt_State_desc, n.state());
  auto tb = cyclone::Topic::create(*p, &rdip_rt_BridgeStats_desc, n.stats());
  if (!ts || !tb) return std::fprintf(stderr, "rt_stalled_reader: %s\n", (!ts ? ts : tb).message().c_str()), 2;
  auto rs = cyclone::Reader<rdip_rt_State>::create(*p, *ts, cyclone::qos::state_all(50ms));
  auto rb = cyclone::Reader<rdip_rt_BridgeStats>::create(*p, *tb, cyclone::qos::stats());
  if (!rs || !rb) return std::fprintf(stderr, "rt_stalled_reader: %s\n", (!rs ? rs.message() : rb.message()).c_str()), 2;
  // --seconds counts from the match (secured discovery on a loaded machine can take seconds);
  // no match within 60 s is exit 3.
  const auto give_up = std::chrono::steady_clock::now() + 60s;
  while (!(rs->matched_writers() > 0 && rb->matched_writers() > 0)) {
    if (std::chrono::steady_clock::now() > give_up) return std::fprintf(stderr, "rt_stalled_reader: no match in 60 s\n"), 3;
    std::this_thread::sleep_for(5ms);
  }
  std::printf("matched\n");
  std::fflush(stdout);
  std::this_thread::sleep_for(std::chrono::duration<double>(seconds));
  return 0;
}
