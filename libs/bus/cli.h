// The command-line options every training-plane service shares (its bus), for CLI11.
#pragma once

#include <CLI/CLI.hpp>

#include "bus/bus.h"

namespace rdip::bus {

inline void add_bus_options(CLI::App& app, BusOptions& o) {
  app.add_option("--domain", o.domain_id, "DDS domain id")->capture_default_str();
  app.add_option("--qos-file", o.profiles_file, "QoS profile XML (default: $RDIP_QOS_PROFILES or deploy/qos/rdip_fastdds_profiles.xml)");
  app.add_option("--participant-profile", o.participant_profile, "Participant profile of the QoS file")->capture_default_str();
  app.add_option("--discovery-server", o.discovery_server, "IP:PORT of a Fast DDS discovery server to join as a client");
}

}  // namespace rdip::bus
