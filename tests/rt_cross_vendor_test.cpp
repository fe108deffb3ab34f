// Cross-vendor: a Fast DDS participant (the same idl/rt.idl through fastddsgen) reads the
// hardware bridge's State (Cyclone) and changes the controller's target (Cyclone), seen in the
// controller's Commands. Both vendors on 127.0.0.1 with multicast (../shared/notes/dds.md);
// Fast DDS without shared memory, so nothing is left in /dev/shm. Domain 76; and the same with
// DDS-Security on both sides (Cyclone's plugins in the bridge, Fast DDS's in the reader), domain 176.
#include <gtest/gtest.h>

#include <chrono>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <memory>
#include <thread>

#include "core/constants.h"
#include "fastdds/rt.h"
#include "fastdds/rtPubSubTypes.h"
#include "rt_process.h"
#include "bus/bus.h"

namespace rdip::test {
namespace {

using namespace std::chrono_literals;
namespace fdds = eprosima::fastdds::dds;

class FastClient {
 public:
  struct Identity {
    std::string dir, role;
  };
  // With `security`, the participant joins with Fast DDS's builtin plugins (as libs/bus does).
  explicit FastClient(int domain, const Identity* security = nullptr) {
    fdds::DomainParticipantQos pq;
    if (security)
      for (auto& [name, value] : bus::security_properties(security->dir, security->role))
        pq.properties().properties().emplace_back(name, value);
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    udp->interfaceWhiteList.push_back("127.0.0.1");
    pq.transport().user_transports.push_back(udp);
    pq.transport().use_builtin_transports = false;
    dp_ = fdds::DomainParticipantFactory::get_instance()->create_participant(domain, pq);
    if (!dp_) return;
    sub_ = dp_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    pub_ = dp_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  }
  bool joined() const { return dp_ != nullptr; }
  ~FastClient() {
    if (!dp_) return;
    dp_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(dp_);
  }
  fdds::Topic* topic(fdds::TopicDataType* type, const std::string& name) {
    fdds::TypeSupport ts(type);
    ts->auto_fill_type_information(false);  // Cyclone refuses Fast DDS's type information
    ts->auto_fill_type_object(false);
    ts.register_type(dp_);
    return dp_->create_topic(name, ts.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  }
  fdds::DataReader* reader(fdds::Topic* t, bool reliable) {
    fdds::DataReaderQos q = fdds::DATAREADER_QOS_DEFAULT;
    q.reliability().kind = reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
    q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    q.history().depth = 1;
    return sub_->create_datareader(t, q);
  }
  fdds::DataWriter* latched_writer(fdds::Topic* t) {
    fdds::DataWriterQos q = fdds::DATAWRITER_QOS_DEFAULT;
    q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    q.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
    q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
    q.history().depth = 1;
    return pub_->create_datawriter(t, q);
  }

 private:
  fdds::DomainParticipant* dp_ = nullptr;
  fdds::Subscriber* sub_ = nullptr;
  fdds::Publisher* pub_ = nullptr;
};

template <class T>
bool take(fdds::DataReader* r, T& out) {
  fdds::SampleInfo info;
  bool got = false;
  T s;
  while (r->take_next_sample(&s, &info) == ReturnCode_t::RETCODE_OK)
    if (info.valid_data) out = s, got = true;
  return got;
}

TEST(RtCrossVendor, FastDdsReadsTheBridgesStateAndChangesTheTarget) {
  use_loopback_cyclone();
  const std::string d = "76", prefix = "rt_test/76", port = "6260";
  const std::string key = make_link_key("rt_test_" + d);
  Process rig({RDIP_VIRTUAL_RIG, "--port", port, "--domain", d, "--topic-prefix", prefix, "--link-key", key});
  std::this_thread::sleep_for(100ms);
  // Insecure: this Fast DDS reader joins without DDS-Security (secured: the test below).
  Process bridge({RDIP_BRIDGE, "--rig-port", port, "--port", "6261", "--domain", d, "--topic-prefix", prefix,
                  "--no-realtime", "--link-key", key, "--insecure"});
  Process controller({RDIP_CONTROLLER, "--mode", "lqr", "--target", "0", "--domain", d, "--topic-prefix", prefix});
  {
    FastClient fast(76);
    auto* state = fast.reader(fast.topic(new rdip::rt::StatePubSubType(), prefix + "/state"), false);
    auto* command = fast.reader(fast.topic(new rdip::rt::CommandPubSubType(), prefix + "/command"), false);
    auto* target = fast.latched_writer(fast.topic(new rdip::rt::TargetPubSubType(), prefix + "/target"));
    ASSERT_TRUE(state && command && target);

    rdip::rt::State s;
    std::uint64_t first = 0;
    int received = 0;
    const auto end = std::chrono::steady_clock::now() + 10s;
    while (received < 50 && std::chrono::steady_clock::now() < end) {
      if (take(state, s)) {
        if (received++ == 0) first = s.seq();
        EXPECT_EQ(s.rig(), "rig0");
      }
      std::this_thread::sleep_for(1ms);
    }
    ASSERT_GE(received, 50) << "Fast DDS saw no State from the Cyclone bridge";
    EXPECT_GT(s.seq(), first);
    EXPECT_NEAR(s.alpha(), -kPi, 0.01);  // hanging down

    rdip::rt::Target t;
    t.rig("rig0");
    t.seq(1);
    t.ep(2);
    ASSERT_TRUE(target->write(&t));
    rdip::rt::Command c;
    bool changed = false;
    const auto end2 = std::chrono::steady_clock::now() + 10s;
    while (!changed && std::chrono::steady_clock::now() < end2) {
      if (take(command, c) && c.target_ep() == 2) changed = true;
      std::this_thread::sleep_for(2ms);
    }
    EXPECT_TRUE(changed) << "the controller never steered to the target written by Fast DDS";
  }
  EXPECT_EQ(controller.stop(), 0);
  EXPECT_EQ(bridge.stop(), 0);
  EXPECT_EQ(rig.stop(), 0);
}

// Secured cross-vendor (issue 24 item 4; docs/security.md): the bridge under Cyclone's
// DDS-Security and a Fast DDS participant with the same CA and governance. As the observer, Fast
// DDS reads State and presses the E-stop (the bridge goes to ESTOP), and Fast DDS itself refuses
// it a Command writer; a Fast DDS participant without security gets no State. Domain 176.
TEST(RtCrossVendor, SecuredFastDdsAndSecuredCycloneInteroperate) {
  use_loopback_cyclone();
  const std::string d = "176", prefix = "rt_test/176", port = "6262";
  const std::string key = make_link_key("rt_test_" + d);
  Process rig({RDIP_VIRTUAL_RIG, "--port", port, "--domain", d, "--topic-prefix", prefix, "--link-key", key,
               "--security", rt_security_dir(), "--identity", "rig"});
  std::this_thread::sleep_for(100ms);
  Process bridge({RDIP_BRIDGE, "--rig-port", port, "--port", "6263", "--domain", d, "--topic-prefix", prefix,
                  "--no-realtime", "--link-key", key, "--security", rt_security_dir(), "--identity", "bridge"});
  const auto read_states = [&](fdds::DataReader* state, int want, std::chrono::seconds limit, rdip::rt::State& s) {
    int received = 0;
    const auto end = std::chrono::steady_clock::now() + limit;
    while (state && received < want && std::chrono::steady_clock::now() < end) {
      if (take(state, s)) ++received;
      std::this_thread::sleep_for(1ms);
    }
    return received;
  };
  {
    const FastClient::Identity observer{rt_security_dir(), "observer"};
    FastClient fast(176, &observer);
    ASSERT_TRUE(fast.joined()) << "Fast DDS refused the observer's identity";
    auto* state = fast.reader(fast.topic(new rdip::rt::StatePubSubType(), prefix + "/state"), false);
    ASSERT_TRUE(state);
    rdip::rt::State s;
    const auto t_join = std::chrono::steady_clock::now();
    const int got = read_states(state, 50, 20s, s);
    std::printf("secured Fast DDS observer: %d States in %.1f s\n", got,
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t_join).count());
    ASSERT_GE(got, 50) << "the secured Fast DDS observer read no State from the secured bridge" << bridge.err();
    EXPECT_EQ(s.lifecycle(), rdip::rt::LIFECYCLE_INACTIVE);
    EXPECT_EQ(fast.latched_writer(fast.topic(new rdip::rt::CommandPubSubType(), prefix + "/command")), nullptr)
        << "Fast DDS gave the observer a Command writer";
    auto* press = fast.latched_writer(fast.topic(new rdip::rt::EStopPubSubType(), prefix + "/estop"));
    ASSERT_TRUE(press);
    rdip::rt::EStop e;
    e.rig("rig0");
    e.engaged(true);
    e.reason("rt_cross_vendor_test");
    ASSERT_TRUE(press->write(&e));
    bool stopped = false;
    const auto end = std::chrono::steady_clock::now() + 10s;
    while (!stopped && std::chrono::steady_clock::now() < end)
      stopped = read_states(state, 1, 1s, s) == 1 && s.lifecycle() == rdip::rt::LIFECYCLE_ESTOP;
    EXPECT_TRUE(stopped) << "the bridge did not take the secured Fast DDS observer's E-stop";
  }
  {
    FastClient fast(176);  // unauthenticated
    auto* state = fast.reader(fast.topic(new rdip::rt::StatePubSubType(), prefix + "/state"), false);
    ASSERT_TRUE(state);
    rdip::rt::State s;
    EXPECT_EQ(read_states(state, 1, 3s, s), 0) << "an unauthenticated Fast DDS participant read State";
  }
  EXPECT_EQ(bridge.stop(), 0) << bridge.err();
  EXPECT_EQ(rig.stop(), 0);
}

}  // namespace
}  // namespace rdip::test
