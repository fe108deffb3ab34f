// The security files of one participant (DDS-Security's builtin plugins: PKI-DH authentication,
// access control by signed documents, AES-GCM crypto) and the folder `rdip security init` makes:
//   DIR/ca.pem               the CA certificate: identity CA and permissions CA in one
//   DIR/ca_key.pem           the CA's private key (0600; keep it off the rig, docs/security.md)
//   DIR/governance.p7s       the governance document, S/MIME signed by the CA (.xml beside it)
//   DIR/ROLE/cert.pem        ROLE's identity certificate, signed by the CA
//   DIR/ROLE/key.pem         ROLE's private key (0600)
//   DIR/ROLE/permissions.p7s ROLE's permissions, S/MIME signed by the CA (.xml beside it)
// check() reads every file and says, in one line naming the file, what is wrong with the first
// that is: missing, unreadable, not PEM/S-MIME, not signed by the CA, expired or not yet valid,
// a key that is not the certificate's, permissions without a grant for the certificate.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/result.h"
#include "security/documents.h"

namespace rdip::security {

struct SecurityFiles {
  std::string identity_ca, certificate, private_key, permissions_ca, governance, permissions;

  // ROLE's files in a folder made by init_folder().
  static SecurityFiles in_folder(const std::string& dir, const std::string& role);
  Status check(std::int64_t now) const;
};

struct InitOptions {
  std::vector<std::string> roles;
  int days = 365;      // the roles' certificates and permissions
  int ca_days = 3650;  // the CA
  DomainRange domains;
};

// Makes a CA, the governance and each role's certificate, key and permissions in `dir` (made if
// missing). Refuses a folder that already holds a CA: nothing there is overwritten.
Status init_folder(const std::string& dir, const InitOptions& o, std::int64_t now);
// Rotation: new keys, certificates and permissions for `roles`, valid `days` from `now`, signed by
// the CA already in `dir` (ca.pem, ca_key.pem); a role's old files are replaced whole.
Status renew_roles(const std::string& dir, const std::vector<std::string>& roles, int days, DomainRange domains,
                   std::int64_t now);

}  // namespace rdip::security
