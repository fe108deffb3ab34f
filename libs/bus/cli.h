// The command-line options every training-plane service shares (its bus), for CLI11, declared once:
// the services (add_bus_options), the commands that launch them (add_launch_bus_options: rdip train
// and rdip make-policy --workers) and the launcher's argv for each service (bus_argv).
#pragma once

#include <CLI/CLI.hpp>

#include <filesystem>
#include <string>
#include <vector>

#include "bus/bus.h"
#include "core/command_line.h"

namespace rdip::bus {

// Each checked as it is parsed, so that a bad value is refused naming the flag.
inline CLI::Validator ipv4_port() {
  return CLI::Validator(
      [](std::string& s) { return is_ipv4_port(s) ? std::string() : "must be IPV4:PORT (port 1..65535), got '" + s + "'"; }, "");
}
inline CLI::Validator ipv4_peer() {
  return CLI::Validator(
      [](std::string& s) { return is_ipv4_peer(s) ? std::string() : "must be IPV4 or IPV4:PORT, got '" + s + "'"; }, "");
}

namespace detail {
// --domain, --qos-file, --participant-profile, --discovery-server, --peers and --security, each help
// beginning with `prefix`; `absolute`: the two paths made absolute (a launcher's saved command
// line resumes from any directory) instead of checked to exist now.
inline std::vector<CLI::Option*> declare_bus(CLI::App& app, BusOptions& o, const std::string& prefix, bool absolute) {
  const auto abs_path = [](std::string p) { return std::filesystem::absolute(p).string(); };
  std::vector<CLI::Option*> v;
  // Fast DDS's default port mapping (7400 + 250 * domain) leaves the port range above 232.
  v.push_back(app.add_option("--domain", o.domain_id, prefix + "DDS domain id")->capture_default_str()->check(in_range(0, 232)));
  CLI::Option* qos = app.add_option("--qos-file", o.profiles_file,
                                    prefix + "QoS profile XML (default: $RDIP_QOS_PROFILES or deploy/qos/rdip_fastdds_profiles.xml)");
  v.push_back(absolute ? qos->check(CLI::ExistingFile)->transform(abs_path, "", "absolute path") : qos->check(CLI::ExistingFile));
  v.push_back(app.add_option("--participant-profile", o.participant_profile,
                             prefix + "Participant profile of the QoS file (rdip_participant_network: several hosts)")
                  ->capture_default_str()
                  ->check(text_length(1, 255)));
  v.push_back(app.add_option("--discovery-server", o.discovery_server,
                             prefix + "IP:PORT of a Fast DDS discovery server to join as a client")
                  ->check(ipv4_port()));
  v.push_back(app.add_option("--peers", o.peers,
                             prefix + "IPV4[:PORT],... of the plane's other hosts, announced to by unicast (where "
                                      "multicast does not reach; with --security instead of a discovery server)")
                  ->delimiter(',')
                  ->check(ipv4_peer()));
  CLI::Option* security = app.add_option("--security", o.security_dir,
                                         prefix + "DDS-Security: the folder made by `rdip security init` (docs/security.md)");
  v.push_back(absolute ? security->transform(abs_path, "", "absolute path") : security->check(CLI::ExistingDirectory));
  return v;
}
}  // namespace detail

// `identity`: the DDS-Security role the service joins as by default (worker, buffer, learner,
// monitor; docs/security.md); --identity needs --security.
inline void add_bus_options(CLI::App& app, BusOptions& o, const std::string& identity) {
  const std::vector<CLI::Option*> v = detail::declare_bus(app, o, "", false);
  o.identity = identity;
  app.add_option("--identity", o.identity, "DDS-Security: the role whose certificate and permissions to use")
      ->capture_default_str()
      ->check(text_length(1, 63))
      ->needs(v.back());
}

// The same options for a command that launches the plane's services (rdip train --workers, rdip
// make-policy --workers), each help beginning with `prefix`: all but --identity (each service
// joins as its own role), the paths made absolute. Returns them (the caller's "only with
// --workers" and what a --resume may change).
inline std::vector<CLI::Option*> add_launch_bus_options(CLI::App& app, BusOptions& o, const std::string& prefix) {
  return detail::declare_bus(app, o, prefix, true);
}

// For a launcher's --resume: each of add_launch_bus_options's `declared` options that was given
// (in `given`) replaces the saved one (in `saved`); the others stay as saved.
inline void take_given(const std::vector<CLI::Option*>& declared, const BusOptions& given, BusOptions& saved) {
  const auto was_given = [&](std::size_t k) { return k < declared.size() && declared[k]->count() > 0; };
  if (was_given(0)) saved.domain_id = given.domain_id;  // declare_bus's order
  if (was_given(1)) saved.profiles_file = given.profiles_file;
  if (was_given(2)) saved.participant_profile = given.participant_profile;
  if (was_given(3)) saved.discovery_server = given.discovery_server;
  if (was_given(4)) saved.peers = given.peers;
  if (was_given(5)) saved.security_dir = given.security_dir;
}

// The flags that give `o` to add_bus_options's parser: --domain; --qos-file,
// --participant-profile, --discovery-server and --peers where they are not the defaults; --security and
// --identity where security is on.
inline std::vector<std::string> bus_argv(const BusOptions& o) {
  std::vector<std::string> a = {"--domain", std::to_string(o.domain_id)};
  if (!o.profiles_file.empty()) a.insert(a.end(), {"--qos-file", o.profiles_file});
  if (o.participant_profile != BusOptions{}.participant_profile) a.insert(a.end(), {"--participant-profile", o.participant_profile});
  if (!o.discovery_server.empty()) a.insert(a.end(), {"--discovery-server", o.discovery_server});
  if (!o.peers.empty()) {
    std::string list;
    for (const std::string& p : o.peers) list += (list.empty() ? "" : ",") + p;
    a.insert(a.end(), {"--peers", list});
  }
  if (!o.security_dir.empty()) a.insert(a.end(), {"--security", o.security_dir, "--identity", o.identity});
  return a;
}

}  // namespace rdip::bus
