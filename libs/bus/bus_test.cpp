// libs/bus against real Fast DDS participants in one process (domain 10): a reliable stream,
// a TRANSIENT_LOCAL late joiner, named-profile errors, and clean deletion.
#include "bus/bus.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <thread>

#include "bus/plane.h"
#include "bus/policy_chunks.h"
#include "security/documents.h"
#include "fastdds/trainPubSubTypes.h"

namespace rdip::bus {
namespace {

using namespace std::chrono_literals;
constexpr int kDomain = 10;

BusOptions options(const std::string& name) {
  BusOptions o;
  o.domain_id = kDomain;
  o.name = name;
  return o;
}


TEST(Bus, ReliableStreamArrivesInOrder) {
  auto a = Participant::create(options("bus_test_a"));
  auto b = Participant::create(options("bus_test_b"));
  ASSERT_TRUE(a.ok()) << a.message();
  ASSERT_TRUE(b.ok()) << b.message();
  auto w = a->writer<idl::TransitionBatch, idl::TransitionBatchPubSubType>("bus_test/transitions", "transitions_writer");
  auto r = b->reader<idl::TransitionBatch, idl::TransitionBatchPubSubType>("bus_test/transitions", "transitions_reader");
  ASSERT_TRUE(w.ok()) << w.message();
  ASSERT_TRUE(r.ok()) << r.message();
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (w->matched() < 1 && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(10ms);
  ASSERT_EQ(w->matched(), 1);
  for (int i = 0; i < 20; ++i) {
    idl::TransitionBatch t;
    t.worker("w");
    t.seq(static_cast<std::uint64_t>(i));
    t.obs(std::vector<float>(100, static_cast<float>(i)));
    ASSERT_TRUE(w->write(t).ok());
  }
  WaitSet ws;
  ws.attach(*r);
  int got = 0;
  while (got < 20 && std::chrono::steady_clock::now() < deadline) {
    ws.wait(100ms);
    idl::TransitionBatch t;
    while (r->take(t)) {
      EXPECT_EQ(t.seq(), static_cast<std::uint64_t>(got));
      EXPECT_EQ(t.obs().size(), 100u);
      ++got;
    }
  }
  EXPECT_EQ(got, 20);
}

TEST(Bus, LateReaderGetsTheLatestPolicyChunks) {
  auto a = Participant::create(options("bus_test_policy_w"));
  ASSERT_TRUE(a.ok()) << a.message();
  auto w = a->writer<idl::PolicyWeights, idl::PolicyWeightsPubSubType>("bus_test/policy", "policy_writer");
  ASSERT_TRUE(w.ok()) << w.message();
  for (std::uint32_t version = 1; version <= 3; ++version)
    for (std::uint32_t chunk = 0; chunk < 2; ++chunk) {
      idl::PolicyWeights p;
      p.chunk_index(chunk);
      p.chunk_count(2);
      p.version(version);
      ASSERT_TRUE(w->write(p).ok());
    }
  auto b = Participant::create(options("bus_test_policy_r"));
  ASSERT_TRUE(b.ok()) << b.message();
  auto r = b->reader<idl::PolicyWeights, idl::PolicyWeightsPubSubType>("bus_test/policy", "policy_reader");
  ASSERT_TRUE(r.ok()) << r.message();
  std::vector<std::uint32_t> versions(2, 0);
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  int got = 0;
  while (got < 2 && std::chrono::steady_clock::now() < deadline) {
    r->wait(100ms);
    idl::PolicyWeights p;
    while (r->take(p)) {
      versions.at(p.chunk_index()) = p.version();
      ++got;
    }
  }
  EXPECT_EQ(got, 2);  // only the latest of each chunk
  EXPECT_EQ(versions, (std::vector<std::uint32_t>{3, 3}));
}

TEST(Bus, UnknownProfilesAndFilesAreErrors) {
  BusOptions o = options("bus_test_bad");
  o.participant_profile = "no_such_profile";
  auto p = Participant::create(o);
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.message().find("no_such_profile"), std::string::npos) << p.message();
  o = options("bus_test_bad");
  o.profiles_file = "/nonexistent/profiles.xml";
  p = Participant::create(o);
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.message().find("/nonexistent/profiles.xml"), std::string::npos) << p.message();
  auto ok = Participant::create(options("bus_test_bad"));
  ASSERT_TRUE(ok.ok()) << ok.message();
  auto w = ok->writer<idl::TransitionBatch, idl::TransitionBatchPubSubType>("bus_test/x", "no_such_writer");
  ASSERT_FALSE(w.ok());
  EXPECT_NE(w.message().find("no_such_writer"), std::string::npos) << w.message();
}

TEST(Bus, WakeEndsAWait) {
  WaitSet ws;
  std::thread t([&] { std::this_thread::sleep_for(50ms); ws.wake(); });
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_TRUE(ws.wait(5000ms));
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 2s);
  t.join();
}

// The default actor (10 -> 256 -> 256 -> 2) has 69 122 parameters: five chunks.
TEST(PolicyChunks, SplitAndAssembleTheLatestCompleteVersion) {
  std::vector<float> v1(69122), v2(69122);
  for (std::size_t i = 0; i < v1.size(); ++i) v1[i] = static_cast<float>(i), v2[i] = -static_cast<float>(i);
  const std::vector<std::uint32_t> dims{10, 256, 256, 2};
  const auto c1 = split_policy(v1.data(), v1.size(), dims, 1, 100);
  const auto c2 = split_policy(v2.data(), v2.size(), dims, 2, 200);
  ASSERT_EQ(c1.size(), 5u);
  PolicyAssembler a;
  for (const auto& c : c1) a.add(c);  // in order, as one reliable writer delivers them
  EXPECT_EQ(a.version(), 1u);
  EXPECT_EQ(a.params(), v1);
  // A late reader may get chunks of two versions (keyed, KEEP_LAST 1 per chunk): a version is
  // applied only once every chunk holds it; nothing mixes.
  const auto c3 = split_policy(v1.data(), v1.size(), dims, 3, 300);
  EXPECT_FALSE(a.add(c2[0]));
  EXPECT_FALSE(a.add(c3[1]));
  for (std::size_t i = 1; i < 4; ++i) EXPECT_FALSE(a.add(c2[i]));
  EXPECT_FALSE(a.add(c2[4]));  // chunk 1 already holds version 3
  EXPECT_EQ(a.version(), 1u);
  for (std::size_t i = 0; i < 5; ++i) EXPECT_EQ(a.add(c3[i]), i == 4);
  EXPECT_EQ(a.version(), 3u);
  EXPECT_EQ(a.updates(), 300u);
  EXPECT_EQ(a.params(), v1);
  EXPECT_EQ(a.dims(), dims);
  EXPECT_FALSE(a.add(c1[0]));  // older chunks change nothing
  EXPECT_EQ(a.latest_seen(), 3u);
  auto bad = c2[1];
  bad.data()[3] = NAN;
  EXPECT_FALSE(a.add(bad));
  EXPECT_EQ(a.rejected(), 1u);
}

// Every topic of the training plane has a DDS-Security grant (libs/security/documents.cpp): some
// training kind publishes it and some reads it, by the suffix its permissions name ("*/NAME").
TEST(Bus, EveryPlaneTopicHasAPublisherAndAReaderRole) {
  namespace pl = plane;
  for (const char* name : {pl::kTransitions, pl::kInsertFlow, pl::kInsertAck, pl::kSampleRequest, pl::kSampleBatch,
                           pl::kPriorityUpdate, pl::kPolicy, pl::kLearnerMetrics, pl::kBufferStats, pl::kWorkerStats,
                           pl::kHealth}) {
    const std::string n = name, suffix = n.substr(n.rfind('/') + 1);
    bool published = false, read = false;
    for (const auto& k : security::role_kinds()) {
      if (k.plane != security::Plane::kTraining) continue;
      published |= std::find(k.publish.begin(), k.publish.end(), suffix) != k.publish.end();
      read |= std::find(k.subscribe.begin(), k.subscribe.end(), suffix) != k.subscribe.end();
    }
    EXPECT_TRUE(published && read) << n;
  }
}

}  // namespace
}  // namespace rdip::bus
