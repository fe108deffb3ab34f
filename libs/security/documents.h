// The DDS-Security governance and permissions documents (OMG DDS-Security 1.1 §9.4.1.2-3) of the
// real-time plane, and its roles. The governance protects every topic of the domains: joining
// needs an authenticated identity with permissions (no unauthenticated participant), discovery,
// liveliness, metadata and data are encrypted (AES-GCM), reads and writes are access controlled.
// A role's permissions name the topics it may publish and subscribe to by the suffix after the
// topic prefix ("*/command"), so that any --topic-prefix is covered (docs/security.md).
#pragma once

#include <string>
#include <vector>

#include "core/result.h"
#include "security/pki.h"

namespace rdip::security {

// The real-time plane (Cyclone DDS, libs/cyclone/rt_topics.h) or the training plane (Fast DDS,
// libs/bus/plane.h). One CA, governance and folder serve both; a role belongs to one.
enum class Plane { kRealtime, kTraining };

// What a role may do on its plane.
struct RoleGrant {
  std::string kind;  // real-time: bridge, controller, runner, recorder, observer, rig;
                     // training: worker, buffer, learner, monitor
  std::vector<std::string> publish, subscribe;  // topic suffixes: "state", "command", "transitions", ...
  Plane plane = Plane::kRealtime;
};

// The kinds of role and what each may do; a role is named KIND or KIND-SUFFIX (controller-b).
const std::vector<RoleGrant>& role_kinds();
// The grant of a role name, or an error naming the kinds there are.
Result<RoleGrant> grant_for(const std::string& role);
// Role names with the groups expanded: "realtime" (the six real-time kinds), "training" (the
// four training kinds), "all" (both); an empty list is "all". Other names pass unchanged.
std::vector<std::string> expand_roles(const std::vector<std::string>& roles);

struct DomainRange {
  int min = 0, max = 230;  // Cyclone 0.10 parses domain ids 0..230 in these documents
};

std::string governance_xml(DomainRange domains);
// The permissions of the identity `subject` ("CN=controller,O=rdip") holding `grant`, valid `v`.
std::string permissions_xml(const std::string& subject, const RoleGrant& grant, DomainRange domains, Validity v);
// "2026-12-24T06:00:00" (UTC): the date form of <not_before> and <not_after>.
std::string xml_date(std::int64_t t);

// The validity of the grant for `subject` in a permissions document, or an error when it has none.
Result<Validity> permissions_validity(const std::string& xml, const std::string& subject);

}  // namespace rdip::security
