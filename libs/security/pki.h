// The public-key pieces of DDS-Security (OMG DDS-Security 1.1 §9.3, the builtin PKI-DH plugin),
// made and checked with OpenSSL's libcrypto: EC P-256 keys, X.509 certificates signed by one CA
// (the identity CA and the permissions CA are the same here), and S/MIME signatures of the
// governance and permissions documents (§9.4.1.2: "signed by the Permissions CA", PKCS#7 in
// S/MIME form, clear text inside). Every call returns its error as a value naming what is wrong;
// no call keeps state. PEM texts are passed as strings; the caller writes them to files.
#pragma once

#include <cstdint>
#include <string>

#include "core/result.h"

namespace rdip::security {

// Seconds since the Unix epoch (UTC).
struct Validity {
  std::int64_t not_before = 0;
  std::int64_t not_after = 0;
};

// A certificate and its private key, PEM.
struct KeyPair {
  std::string certificate;
  std::string private_key;
};

// A self-signed CA certificate ("O=rdip,CN=<common_name>") on a fresh P-256 key.
Result<KeyPair> make_ca(const std::string& common_name, Validity v);
// A leaf certificate ("O=rdip,CN=<common_name>") on a fresh P-256 key, signed by `ca`.
Result<KeyPair> issue(const KeyPair& ca, const std::string& common_name, Validity v);
// `text` signed by `signer` as a detached clear-text S/MIME message (what `openssl smime -sign
// -text` writes, and what Cyclone's access control reads).
Result<std::string> smime_sign(const std::string& text, const KeyPair& signer);

// The certificate's subject as a DDS-Security permissions <subject_name> ("CN=...,O=...").
Result<std::string> subject_name(const std::string& certificate_pem);
// Checks that `certificate_pem` parses, was signed by `ca_pem` and is valid at `now` (Unix s):
// the error says which ("expired on 2026-01-02 00:00:00 UTC", "not signed by the CA", ...).
Status verify_certificate(const std::string& certificate_pem, const std::string& ca_pem, std::int64_t now);
// Checks that the private key parses and belongs to the certificate.
Status verify_key_pair(const std::string& certificate_pem, const std::string& private_key_pem);
// Checks an S/MIME document's signature against `ca_pem` (only a certificate issued by the CA,
// or the CA itself, may have signed it); the signed text on success.
Result<std::string> verify_smime(const std::string& smime, const std::string& ca_pem);
// The validity of a certificate, for a message or a check.
Result<Validity> certificate_validity(const std::string& certificate_pem);
// `t` as UTC by strftime's `format`; by default "2026-12-24 06:00:00 UTC".
std::string utc_text(std::int64_t t, const char* format = "%Y-%m-%d %H:%M:%S UTC");

}  // namespace rdip::security
