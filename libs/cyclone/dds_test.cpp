#include "cyclone/dds.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <thread>
#include <vector>

#include "cyclone/rt_topics.h"

namespace rdip::cyclone {
namespace {

using namespace std::chrono_literals;

class CycloneTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    ::setenv("CYCLONEDDS_URI", "file://" RDIP_SOURCE_DIR "/deploy/cyclone/loopback.xml", 1);
  }
};

template <class F>
bool eventually(F f, std::chrono::milliseconds limit = 3000ms) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    if (f()) return true;
    std::this_thread::sleep_for(2ms);
  }
  return false;
}

TEST_F(CycloneTest, WriterAndReaderExchangeBoundedSamples) {
  auto p = Participant::create(60);
  ASSERT_TRUE(p) << p.message();
  auto t = Topic::create(*p, &rdip_rt_Target_desc, "rt_test/cyclone/target");
  ASSERT_TRUE(t) << t.message();
  auto w = Writer<rdip_rt_Target>::create(*p, *t, qos::latched());
  auto r = Reader<rdip_rt_Target>::create(*p, *t, qos::latched());
  ASSERT_TRUE(w && r);
  ASSERT_TRUE(eventually([&] { return w->matched_readers() == 1; }));
  rdip_rt_Target s{};
  set_string(s.rig, "rig-with-a-name-longer-than-thirty-two-characters");
  s.seq = 7;
  s.ep = 2;
  ASSERT_TRUE(w->write(s));
  rdip_rt_Target got{};
  ASSERT_TRUE(eventually([&] { return r->take_latest(got) > 0; }));
  EXPECT_EQ(got.ep, 2);
  EXPECT_EQ(got.seq, 7u);
  EXPECT_EQ(std::string(got.rig).size(), 32u);  // truncated to the IDL bound
}

TEST_F(CycloneTest, DeadlineMissesAreCountedOnBothSides) {
  auto p = Participant::create(61);
  ASSERT_TRUE(p);
  auto t = Topic::create(*p, &rdip_rt_State_desc, "rt_test/cyclone/state");
  ASSERT_TRUE(t);
  auto w = Writer<rdip_rt_State>::create(*p, *t, qos::state(5ms));
  auto r = Reader<rdip_rt_State>::create(*p, *t, qos::state(10ms));
  ASSERT_TRUE(w && r);
  ASSERT_TRUE(eventually([&] { return w->matched_readers() == 1; }));
  rdip_rt_State s{};
  set_string(s.rig, "r");
  ASSERT_TRUE(w->write(s));
  std::this_thread::sleep_for(60ms);  // no sample for 60 ms: several 5 ms and 10 ms periods
  EXPECT_GE(w->deadline_missed(), 5u);
  EXPECT_GE(r->deadline_missed(), 2u);
}

TEST_F(CycloneTest, GuardConditionWakesTheWaitSet) {
  auto p = Participant::create(62);
  ASSERT_TRUE(p);
  auto g = GuardCondition::create(*p);
  auto ws = WaitSet::create(*p);
  ASSERT_TRUE(g && ws);
  ASSERT_TRUE(ws->attach(*g));
  EXPECT_EQ(ws->wait(10ms), 0);
  std::thread t([&] { g->set(); });
  EXPECT_EQ(ws->wait(2s), 1);
  t.join();
  EXPECT_TRUE(g->triggered());
}

TEST_F(CycloneTest, TakeManyReturnsEveryPendingSampleInOrder) {
  auto p = Participant::create(63);
  ASSERT_TRUE(p);
  auto t = Topic::create(*p, &rdip_rt_State_desc, "rt_test/cyclone/state_all");
  ASSERT_TRUE(t);
  auto w = Writer<rdip_rt_State>::create(*p, *t, qos::state(1ms));
  auto r = Reader<rdip_rt_State>::create(*p, *t, qos::state_all(50ms));
  ASSERT_TRUE(w && r);
  ASSERT_TRUE(eventually([&] { return w->matched_readers() == 1; }));
  rdip_rt_State s{};
  set_string(s.rig, "r");
  for (int i = 0; i < 300; ++i) {  // more than one chunk of dds_take
    s.seq = static_cast<unsigned long long>(i);
    ASSERT_TRUE(w->write(s));
  }
  std::vector<rdip_rt_State> got(500);
  int n = 0;
  ASSERT_TRUE(eventually([&] { return (n += r->take_many(got.data() + n, 500 - n)) >= 300; }));
  ASSERT_EQ(n, 300);
  for (int i = 0; i < n; ++i) ASSERT_EQ(got[static_cast<std::size_t>(i)].seq, static_cast<unsigned long long>(i));
  EXPECT_EQ(r->take_many(got.data(), 10), 0);
}

// The writers of the real-time loops never wait for a full history (rt_topics.h, kNeverBlock):
// Cyclone's default max_blocking_time of 100 ms could hold a 1 kHz loop for 100 periods.
TEST_F(CycloneTest, RealTimeWritersNeverBlockOthersKeepTheDefault) {
  auto p = Participant::create(197);
  ASSERT_TRUE(p) << p.message();
  auto t = Topic::create(*p, &rdip_rt_BridgeStats_desc, "rt_test/cyclone/blocking");
  ASSERT_TRUE(t);
  const auto blocking = [&](const QosSpec& q) {
    auto w = Writer<rdip_rt_BridgeStats>::create(*p, *t, q);
    EXPECT_TRUE(w) << w.message();
    dds_qos_t* qos = dds_create_qos();
    dds_get_qos(w->handle(), qos);
    dds_reliability_kind_t kind{};
    dds_duration_t max_blocking = -1;
    EXPECT_TRUE(dds_qget_reliability(qos, &kind, &max_blocking));
    dds_delete_qos(qos);
    return max_blocking;
  };
  EXPECT_EQ(blocking(qos::state(1ms)), 0);
  EXPECT_EQ(blocking(qos::command(20ms)), 0);
  EXPECT_EQ(blocking(qos::stats()), 0);
  EXPECT_EQ(blocking(qos::event()), DDS_MSECS(100));  // operators' events may wait to be delivered
}

TEST(WriteCounters, CountsRefusedAndSlowWritesAndKeepsTheLongest) {
  WriteCounters c;
  EXPECT_TRUE(c.time([] { return true; }, std::chrono::seconds(1)));
  EXPECT_FALSE(c.time([] { return false; }, std::chrono::seconds(1)));
  EXPECT_TRUE(c.time([] {
    std::this_thread::sleep_for(3ms);
    return true;
  }, 1ms));
  EXPECT_EQ(c.writes, 3u);
  EXPECT_EQ(c.failed, 1u);
  EXPECT_EQ(c.slow, 1u);
  EXPECT_GE(c.max_ns, 3'000'000);
}

TEST_F(CycloneTest, BadDomainIsAnErrorValue) {
  auto p = Participant::create(999);
  ASSERT_FALSE(p);
  EXPECT_NE(p.message().find("999"), std::string::npos);
}

}  // namespace
}  // namespace rdip::cyclone
