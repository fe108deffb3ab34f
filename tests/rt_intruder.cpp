// rt_intruder: a participant that tries to take over a rig, for rt_security_test: it joins the
// domain (insecure, or as an identity of a --security folder), creates a writer of each thing
// that moves the motor and a State reader, then for --seconds sends ACTIVATE, E-stop releases and
// Commands (u = --u) while counting the States it receives. One JSON line on stdout says what
// was refused: {"participant": "ok", "command": "refused: ...", ..., "states": N}. Exit 0 when it
// ran (refusals are results), 2 when it could not join.
#include <CLI/CLI.hpp>

#include <chrono>
#include <cstdio>
#include <list>
#include <string>
#include <thread>

#include "cyclone/rt_topics.h"
#include "rt_samples.h"

namespace {

using namespace rdip;
using namespace rdip::test;
using namespace std::chrono_literals;

template <class T>
std::string verdict(const Result<T>& r) {
  return r ? "ok" : "refused: " + r.message();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Tries to drive a rig over DDS", "rt_intruder"};
  int domain = 0;
  std::string prefix = "rdip/rt", dir, identity;
  double seconds = 2, u = 20;
  bool press = false, cyclone_only = false;
  app.add_option("--domain", domain)->required();
  app.add_option("--topic-prefix", prefix);
  app.add_option("--security", dir);
  app.add_option("--identity", identity);
  app.add_option("--seconds", seconds);
  app.add_option("--u", u);
  app.add_flag("--press", press, "press the E-stop once at the start");
  app.add_flag("--cyclone-only", cyclone_only, "join without rdip's check of the files: Cyclone alone judges them");
  CLI11_PARSE(app, argc, argv);
  std::optional<security::SecurityFiles> files;
  if (!dir.empty()) files = security::SecurityFiles::in_folder(dir, identity);
  auto p = cyclone_only && files ? cyclone::Participant::create_unchecked(domain, *files)
                                 : cyclone::Participant::create(domain, files);
  if (!p) {
    std::printf("{\"participant\": \"%s\"}\n", p.message().c_str());
    return 2;
  }
  const cyclone::RtTopicNames n{prefix};
  std::list<cyclone::Topic> topics;  // stable addresses: the endpoints refer to them
  // Each endpoint with its own topic: a topic the permissions do not cover is refused too.
  const auto endpoint = [&p, &topics](const dds_topic_descriptor_t* d, const std::string& name, auto make) {
    auto t = cyclone::Topic::create(*p, d, name);
    if (!t) return decltype(make(*t))(Error{t.message()});
    topics.push_back(std::move(*t));
    return make(topics.back());
  };
  auto state = endpoint(&rdip_rt_State_desc, n.state(), [&](const cyclone::Topic& t) {
    return cyclone::Reader<rdip_rt_State>::create(*p, t, cyclone::qos::state(50ms));
  });
  auto command = endpoint(&rdip_rt_Command_desc, n.command(), [&](const cyclone::Topic& t) {
    return cyclone::Writer<rdip_rt_Command>::create(*p, t, cyclone::qos::command(20ms));
  });
  auto lifecycle = endpoint(&rdip_rt_LifecycleRequest_desc, n.lifecycle(), [&](const cyclone::Topic& t) {
    return cyclone::Writer<rdip_rt_LifecycleRequest>::create(*p, t, cyclone::qos::event());
  });
  auto estop = endpoint(&rdip_rt_EStop_desc, n.estop(), [&](const cyclone::Topic& t) {
    return cyclone::Writer<rdip_rt_EStop>::create(*p, t, cyclone::qos::latched());
  });
  auto release = endpoint(&rdip_rt_EStop_desc, n.estop_release(), [&](const cyclone::Topic& t) {
    return cyclone::Writer<rdip_rt_EStop>::create(*p, t, cyclone::qos::event());
  });
  std::this_thread::sleep_for(500ms);  // discovery (and, secured, the handshake)
  if (press && estop) estop->write(estop_sample(true));
  long states = 0;
  unsigned long long seq = 0;
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  for (int k = 0; std::chrono::steady_clock::now() < end; ++k) {
    rdip_rt_State s;
    if (state) states += state->take_latest(s);
    if (command) command->write(command_sample(++seq, u));
    if (k % 50 == 0) {
      if (lifecycle) lifecycle->write(lifecycle_request(++seq, rdip_rt_TRANSITION_ACTIVATE));
      if (release && !press) release->write(estop_sample(false));
    }
    std::this_thread::sleep_for(2ms);
  }
  std::printf("{\"participant\": \"ok\", \"state\": \"%s\", \"command\": \"%s\", \"lifecycle\": \"%s\", \"estop\": \"%s\", "
              "\"release\": \"%s\", \"states\": %ld}\n",
              verdict(state).c_str(), verdict(command).c_str(), verdict(lifecycle).c_str(), verdict(estop).c_str(),
              verdict(release).c_str(), states);
  return 0;
}
