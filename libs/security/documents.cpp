#include "security/documents.h"

#include <algorithm>
#include <ctime>
#include <regex>

namespace rdip::security {

const std::vector<RoleGrant>& role_kinds() {
  // Everyone authenticated reads State, the bridge's statistics and the E-stop, and may press the
  // E-stop; releasing it (estop_release), Target, lifecycle requests and disturbances are the
  // operators' (runner, recorder); Command is the controller's, and the recorder's: `rdip record`
  // with an excitation is the controller of an identification run (docs/security.md).
  static const std::vector<RoleGrant> kinds = {
      {"bridge", {"state", "bridge_stats"}, {"command", "estop_release", "lifecycle"}},
      {"controller", {"command"}, {"target"}},
      {"runner", {"target", "lifecycle", "estop_release", "disturbance"}, {"target"}},
      {"recorder", {"command", "lifecycle", "estop_release", "target"}, {"command", "lifecycle"}},
      {"observer", {}, {"command", "target", "lifecycle", "disturbance", "estop_release"}},
      {"rig", {}, {"disturbance"}},
      // The training plane (libs/bus/plane.h): workers send transitions and act with the policy
      // versions; the buffer stores transitions and serves samples; the learner asks for samples
      // and publishes policies and metrics; a monitor only reads the metrics and heartbeats (no
      // transitions, samples or weights). insert_flow and insert_ack are the buffer's to workers.
      {"worker", {"transitions", "worker_stats", "health"}, {"policy", "insert_flow", "insert_ack"}, Plane::kTraining},
      {"buffer",
       {"sample_batch", "insert_flow", "insert_ack", "buffer_stats", "health"},
       {"transitions", "sample_request", "priority_update"},
       Plane::kTraining},
      {"learner",
       {"sample_request", "priority_update", "policy", "learner_metrics", "health"},
       {"sample_batch"},
       Plane::kTraining},
      {"monitor", {}, {"learner_metrics", "buffer_stats", "worker_stats", "health"}, Plane::kTraining},
  };
  return kinds;
}

std::vector<std::string> expand_roles(const std::vector<std::string>& roles) {
  std::vector<std::string> out;
  const auto add_plane = [&](bool realtime, bool training) {
    for (const RoleGrant& g : role_kinds())
      if ((g.plane == Plane::kRealtime && realtime) || (g.plane == Plane::kTraining && training)) out.push_back(g.kind);
  };
  if (roles.empty()) add_plane(true, true);
  for (const auto& r : roles) {
    if (r == "all" || r == "realtime" || r == "training")
      add_plane(r != "training", r != "realtime");
    else
      out.push_back(r);
  }
  std::vector<std::string> unique;
  for (const auto& r : out)
    if (std::find(unique.begin(), unique.end(), r) == unique.end()) unique.push_back(r);
  return unique;
}

Result<RoleGrant> grant_for(const std::string& role) {
  static const std::regex name("[a-z][a-z0-9_]*(-[a-z0-9_]+)?");
  if (!std::regex_match(role, name))
    return Error{"role '" + role + "' must be KIND or KIND-SUFFIX in lower-case letters, digits and '_'"};
  const std::string kind = role.substr(0, role.find('-'));
  std::string kinds;
  for (const RoleGrant& g : role_kinds()) {
    if (g.kind == kind) {
      RoleGrant r = g;
      if (g.plane == Plane::kTraining) return r;  // the E-stop and State are the real-time plane's
      for (const char* all : {"state", "bridge_stats", "estop"}) r.subscribe.push_back(all);
      r.publish.push_back("estop");
      return r;
    }
    kinds += (kinds.empty() ? "" : ", ") + g.kind;
  }
  return Error{"role '" + role + "' is of no known kind (" + kinds + ")"};
}

std::string xml_date(std::int64_t t) { return utc_text(t, "%Y-%m-%dT%H:%M:%S"); }

namespace {

std::string domains_xml(DomainRange d, const char* indent) {
  return std::string(indent) + "<domains><id_range><min>" + std::to_string(d.min) + "</min><max>" +
         std::to_string(d.max) + "</max></id_range></domains>\n";
}

std::string topics_xml(const char* tag, const std::vector<std::string>& suffixes) {
  if (suffixes.empty()) return "";
  std::string s = std::string("        <") + tag + "><topics>\n";
  for (const auto& t : suffixes) s += "          <topic>*/" + t + "</topic>\n";
  return s + "        </topics></" + tag + ">\n";
}

}  // namespace

std::string governance_xml(DomainRange domains) {
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
         "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd\">\n"
         "  <domain_access_rules>\n"
         "    <domain_rule>\n" +
         domains_xml(domains, "      ") +
         "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
         "      <enable_join_access_control>true</enable_join_access_control>\n"
         "      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n"
         "      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n"
         "      <rtps_protection_kind>NONE</rtps_protection_kind>\n"
         "      <topic_access_rules>\n"
         "        <topic_rule>\n"
         "          <topic_expression>*</topic_expression>\n"
         "          <enable_discovery_protection>true</enable_discovery_protection>\n"
         "          <enable_liveliness_protection>true</enable_liveliness_protection>\n"
         "          <enable_read_access_control>true</enable_read_access_control>\n"
         "          <enable_write_access_control>true</enable_write_access_control>\n"
         "          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>\n"
         "          <data_protection_kind>ENCRYPT</data_protection_kind>\n"
         "        </topic_rule>\n"
         "      </topic_access_rules>\n"
         "    </domain_rule>\n"
         "  </domain_access_rules>\n"
         "</dds>\n";
}

std::string permissions_xml(const std::string& subject, const RoleGrant& grant, DomainRange domains, Validity v) {
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
         "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd\">\n"
         "  <permissions>\n"
         "    <grant name=\"rdip_" + grant.kind + "\">\n"
         "      <subject_name>" + subject + "</subject_name>\n"
         "      <validity><not_before>" + xml_date(v.not_before) + "</not_before><not_after>" + xml_date(v.not_after) +
         "</not_after></validity>\n"
         "      <allow_rule>\n" +
         domains_xml(domains, "        ") + topics_xml("publish", grant.publish) + topics_xml("subscribe", grant.subscribe) +
         "      </allow_rule>\n"
         "      <default>DENY</default>\n"
         "    </grant>\n"
         "  </permissions>\n"
         "</dds>\n";
}

Result<Validity> permissions_validity(const std::string& xml, const std::string& subject) {
  static const std::regex grant(
      "<subject_name>\\s*([^<]*?)\\s*</subject_name>\\s*<validity>\\s*<not_before>\\s*([0-9T:-]+)\\s*</not_before>\\s*"
      "<not_after>\\s*([0-9T:-]+)\\s*</not_after>");
  const auto parse = [](const std::string& s) {
    std::tm tm{};
    if (!strptime(s.c_str(), "%Y-%m-%dT%H:%M:%S", &tm)) return std::int64_t{-1};
    return static_cast<std::int64_t>(timegm(&tm));
  };
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), grant); it != std::sregex_iterator(); ++it)
    if ((*it)[1] == subject) return Validity{parse((*it)[2]), parse((*it)[3])};
  return Error{"it has no grant for " + subject};
}

}  // namespace rdip::security
