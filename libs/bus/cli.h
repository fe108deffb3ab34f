// The command-line options every training-plane service shares (its bus), for CLI11.
#pragma once

#include <CLI/CLI.hpp>

#include "bus/bus.h"
#include "core/command_line.h"

namespace rdip::bus {

// Each checked as it is parsed, so that a bad value is refused naming the flag.
inline CLI::Validator ipv4_port() {
  return CLI::Validator(
      [](std::string& s) { return is_ipv4_port(s) ? std::string() : "must be IPV4:PORT (port 1..65535), got '" + s + "'"; }, "");
}

// `identity`: the DDS-Security role the service joins as by default (worker, buffer, learner,
// monitor; docs/security.md); --identity needs --security.
inline void add_bus_options(CLI::App& app, BusOptions& o, const std::string& identity) {
  // Fast DDS's default port mapping (7400 + 250 * domain) leaves the port range above 232.
  app.add_option("--domain", o.domain_id, "DDS domain id")->capture_default_str()->check(in_range(0, 232));
  app.add_option("--qos-file", o.profiles_file, "QoS profile XML (default: $RDIP_QOS_PROFILES or deploy/qos/rdip_fastdds_profiles.xml)")
      ->check(CLI::ExistingFile);
  app.add_option("--participant-profile", o.participant_profile, "Participant profile of the QoS file")
      ->capture_default_str()
      ->check(text_length(1, 255));
  app.add_option("--discovery-server", o.discovery_server, "IP:PORT of a Fast DDS discovery server to join as a client")
      ->check(ipv4_port());
  o.identity = identity;
  CLI::Option* security =
      app.add_option("--security", o.security_dir, "DDS-Security: the folder made by `rdip security init` (docs/security.md)")
          ->check(CLI::ExistingDirectory);
  app.add_option("--identity", o.identity, "DDS-Security: the role whose certificate and permissions to use")
      ->capture_default_str()
      ->check(text_length(1, 63))
      ->needs(security);
}

}  // namespace rdip::bus
