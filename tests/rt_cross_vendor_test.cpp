// Cross-vendor: a Fast DDS participant (the same idl/rt.idl through fastddsgen) reads the
// hardware bridge's State (Cyclone) and changes the controller's target (Cyclone), seen in the
// controller's Commands. Both vendors on 127.0.0.1 with multicast (../shared/notes/dds.md);
// Fast DDS without shared memory, so nothing is left in /dev/shm. Domain 76.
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

namespace rdip::test {
namespace {

using namespace std::chrono_literals;
namespace fdds = eprosima::fastdds::dds;

class FastClient {
 public:
  explicit FastClient(int domain) {
    fdds::DomainParticipantQos pq;
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    udp->interfaceWhiteList.push_back("127.0.0.1");
    pq.transport().user_transports.push_back(udp);
    pq.transport().use_builtin_transports = false;
    dp_ = fdds::DomainParticipantFactory::get_instance()->create_participant(domain, pq);
    sub_ = dp_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
    pub_ = dp_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  }
  ~FastClient() {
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
  // Insecure: this Fast DDS reader joins without DDS-Security (secured cross-vendor: issue 24 item 2).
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

}  // namespace
}  // namespace rdip::test
