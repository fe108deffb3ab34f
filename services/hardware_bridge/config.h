// hardware_bridge's configuration: what its command line sets (main.cpp), with defaults, and
// validate() naming every problem.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/constants.h"
#include "env/options.h"
#include "estimation/observer.h"
#include "model/params.h"
#include "rig_protocol/encoders.h"
#include "rig_protocol/link_key.h"
#include "safety.h"
#include "security/files.h"

namespace rdip::bridge {

struct Config {
  std::string bind = "127.0.0.1";
  int port = 0;  // local UDP port (0: any)
  std::string rig_ip = "127.0.0.1";
  int rig_port = 47110;
  std::string link_key;        // the rig link's key file (docs/rig_protocol.md, "Key file")
  bool insecure_link = false;  // explicitly unauthenticated
  std::optional<rig::LinkKey> key;  // read from link_key by main
  int domain = 60;
  std::string topic_prefix = "rdip/rt";
  std::string rig_name = "rig0";
  double period_ms = 1.0;
  double state_deadline_ms = 1.0;     // offered DEADLINE of State
  double command_deadline_ms = 20.0;  // requested DEADLINE of Command (controller at 100 Hz)
  int rate_window = 10;               // samples in the rate estimate's difference
  // The rate estimate (docs/rig_protocol.md): difference, compensated or observer; the last two
  // predict on `params` (Table 2, or identified: --params) under the applied u.
  std::string rate_estimator = env::rate_estimate_name(env::rig_encoders().rates);  // the observer
  estimation::ObserverConfig observer;  // the observer's settings; its resolution is `encoders`' (observer_config)
  model::Params params;
  rig::EncoderSpec encoders;
  double alpha_at_zero = -kPi;        // angles at zero counts (power-up hanging down)
  double beta_at_zero = 0.0;
  double theta_at_zero = 0.0;
  SafetyConfig safety;
  bool realtime = true;
  int priority = 80;
  int cpu = -1;                       // pin the loop to this CPU; -1: not pinned
  bool autostart = false;             // ACTIVATE at start
  double duration = 0.0;              // seconds; 0: until a signal
  int stats_every = 100;              // publish BridgeStats every this many loops
  double slow_write_us = 200;         // a DDS write from the loop longer than this is counted slow
  std::optional<security::SecurityFiles> security;  // none: --insecure

  // The observer's configuration, its resolutions those of `encoders`.
  estimation::ObserverConfig observer_config() const {
    estimation::ObserverConfig c = observer;
    c.resolution = {kTwoPi / encoders.counts_theta, kTwoPi / encoders.counts_alpha, kTwoPi / encoders.counts_beta};
    return c;
  }

  std::vector<std::string> validate() const {
    auto p = safety.validate();
    if (port < 0 || port > 65535) p.push_back("port must be 0..65535");
    if (rig_port < 1 || rig_port > 65535) p.push_back("rig_port must be 1..65535");
    if (domain < 0 || domain > 232) p.push_back("domain must be 0..232");
    if (!(period_ms >= 0.1 && period_ms <= 100)) p.push_back("period must be in [0.1, 100] ms");
    if (!(state_deadline_ms >= period_ms)) p.push_back("state_deadline must be >= period");
    if (!(command_deadline_ms > 0)) p.push_back("command_deadline must be > 0 ms");
    if (rate_window < 1 || rate_window >= rig::RateEstimator::kMaxWindow)
      p.push_back("rate_window must be 1.." + std::to_string(rig::RateEstimator::kMaxWindow - 1));
    const auto r = env::parse_rate_estimate(rate_estimator);
    if (!r) p.push_back("rate_estimator: " + r.message());
    if (r && *r == env::RateEstimate::kObserver)
      for (const std::string& q : observer_config().validate()) p.push_back(q);
    for (const std::string& q : model::validate(params)) p.push_back("params: " + q);
    if (!(duration >= 0)) p.push_back("duration must be >= 0");
    if (stats_every < 1) p.push_back("stats_every must be >= 1");
    if (!(slow_write_us >= 0 && slow_write_us <= 1e6)) p.push_back("slow_write must be in [0, 1e6] us");
    if (cpu < -1) p.push_back("cpu must be -1 (not pinned) or a CPU number");
    if (rig_name.empty() || rig_name.size() > 32) p.push_back("rig name must be 1..32 characters");
    return p;
  }
};

}  // namespace rdip::bridge
