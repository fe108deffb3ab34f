// plane_intruder: a participant of the training plane that tries what it should not
// (tests/plane_security_test.cpp). Joins --domain (with --security DIR --identity ROLE, or
// unauthenticated), then for --seconds does one thing:
//   --read-transitions   reads TransitionBatch samples (what workers send the buffer)
//   --write-transitions  writes valid TransitionBatch samples (as a worker would)
//   --write-policy       writes policy version --version (PolicyWeights chunks, as a learner would)
//   --read-metrics       reads LearnerMetrics (what a monitor may read)
// and prints one line "matched M samples N" (M: the most peers its endpoint matched, N: samples
// read or written). With --until-read a reader stops at its first sample (a control that waits
// for a secure handshake without making every refusal wait as long). Exit: 0 ran; 2 could not join (the reason on stderr); 4 its endpoint was
// refused (the reason on stderr: e.g. not allowed by its permissions).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <thread>

#include "bus/bus.h"
#include "bus/plane.h"
#include "bus/policy_chunks.h"
#include "fastdds/trainPubSubTypes.h"
#include "plane_batch.h"

namespace {

using namespace rdip;
using namespace std::chrono_literals;
namespace pl = bus::plane;
using clock_type = std::chrono::steady_clock;

// A marker to look for on the wire (docs/security.md).
idl::TransitionBatch batch(int n) { return test::transition_batch(n, "plane_intruder_batch"); }

bool g_until_read = false;

template <class Endpoint, class Step>
int run_for(Endpoint& e, double seconds, Step step, bool reader = false) {
  int most = 0;
  long n = 0;
  const auto end = clock_type::now() + std::chrono::duration<double>(seconds);
  while (clock_type::now() < end && !(reader && g_until_read && n > 0)) {
    n += step();
    most = std::max(most, e.matched());  // after the step: a first sample may end the loop
  }
  std::printf("matched %d samples %ld\n", most, n);
  return 0;
}

int refused(const std::string& why) {
  std::fprintf(stderr, "plane_intruder: %s\n", why.c_str());
  return 4;
}

}  // namespace

int main(int argc, char** argv) {
  bus::BusOptions o;
  o.name = "plane_intruder";
  std::string what;
  double seconds = 5;
  CLI::App app{"a training-plane participant that tries what it should not", "plane_intruder"};
  app.add_option("--domain", o.domain_id)->required();
  app.add_option("--security", o.security_dir);
  app.add_option("--identity", o.identity);
  app.add_option("--discovery-server", o.discovery_server);
  app.add_option("--seconds", seconds);
  app.add_flag("--until-read", g_until_read);
  std::uint32_t version = 77;
  app.add_option("--version", version);
  auto* g = app.add_option_group("what")->require_option(1);
  for (const char* w : {"--read-transitions", "--write-transitions", "--write-policy", "--read-metrics"})
    g->add_flag_callback(w, [&what, w] { what = w; });
  CLI11_PARSE(app, argc, argv);

  auto p = bus::Participant::create(o);
  if (!p) {
    std::fprintf(stderr, "plane_intruder: %s\n", p.message().c_str());
    return 2;
  }
  if (what == "--read-transitions") {
    auto r = p->reader<idl::TransitionBatch, idl::TransitionBatchPubSubType>(pl::kTransitions, pl::kTransitionsReader);
    if (!r) return refused(r.message());
    idl::TransitionBatch b;
    return run_for(*r, seconds, [&] {
      r->wait(20ms);
      int n = 0;
      while (r->take(b)) ++n;
      return n;
    }, true);
  }
  if (what == "--read-metrics") {
    auto r = p->reader<idl::LearnerMetrics, idl::LearnerMetricsPubSubType>(pl::kLearnerMetrics, pl::kStatsReader);
    if (!r) return refused(r.message());
    idl::LearnerMetrics m;
    return run_for(*r, seconds, [&] {
      r->wait(20ms);
      int n = 0;
      while (r->take(m)) ++n;
      return n;
    }, true);
  }
  if (what == "--write-transitions") {
    auto w = p->writer<idl::TransitionBatch, idl::TransitionBatchPubSubType>(pl::kTransitions, pl::kTransitionsWriter);
    if (!w) return refused(w.message());
    const idl::TransitionBatch b = batch(64);
    return run_for(*w, seconds, [&] {
      std::this_thread::sleep_for(20ms);
      return w->write(b) ? 1 : 0;
    });
  }
  auto w = p->writer<idl::PolicyWeights, idl::PolicyWeightsPubSubType>(pl::kPolicy, pl::kPolicyWriter);
  if (!w) return refused(w.message());
  const std::vector<float> params(4, 0.125f);
  const auto chunks = bus::split_policy(params.data(), params.size(), {2, 2}, version, 1);
  return run_for(*w, seconds, [&] {
    std::this_thread::sleep_for(100ms);
    int n = 0;
    for (const auto& c : chunks) n += w->write(c) ? 1 : 0;
    return n;
  });
}
