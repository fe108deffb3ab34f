#include "security/files.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "core/binary_io.h"

namespace rdip::security {
namespace {

constexpr std::int64_t kDay = 86400;

// The file's text; the error starts with its path.
Result<std::string> read_text(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return Error{path + ": missing"};
  auto b = read_file(path);
  if (!b) return Error{path + ": " + b.message()};
  if (b->empty()) return Error{path + ": empty"};
  return std::string(b->begin(), b->end());
}

// A private key: written 0600 from the start, then renamed over `path`.
Status write_secret(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  if (fd < 0) return Error{"cannot write " + tmp + ": " + std::strerror(errno)};
  const bool ok = ::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size()) && ::fsync(fd) == 0;
  ::close(fd);
  if (!ok || std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    return Error{"cannot write " + path + ": " + std::strerror(errno)};
  }
  return Status::Ok();
}

Status make_folder(const std::string& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec || !std::filesystem::is_directory(dir)) return Error{"cannot make the folder " + dir + ": " + ec.message()};
  return Status::Ok();
}

Status write_signed(const std::string& stem, const std::string& xml, const KeyPair& ca) {
  auto signed_text = smime_sign(xml, ca);
  if (!signed_text) return Error{stem + ".p7s: " + signed_text.message()};
  if (Status st = write_text_atomically(stem + ".xml", xml); !st) return st;
  return write_text_atomically(stem + ".p7s", *signed_text);
}

Status issue_role(const std::string& dir, const std::string& role, const KeyPair& ca, Validity v, DomainRange d) {
  auto grant = grant_for(role);
  if (!grant) return Error{grant.message()};
  auto id = issue(ca, role, v);
  if (!id) return Error{"role " + role + ": " + id.message()};
  auto subject = subject_name(id->certificate);
  if (!subject) return Error{subject.message()};
  const std::string rd = dir + "/" + role;
  if (Status st = make_folder(rd); !st) return st;
  if (Status st = write_secret(rd + "/key.pem", id->private_key); !st) return st;
  if (Status st = write_text_atomically(rd + "/cert.pem", id->certificate); !st) return st;
  return write_signed(rd + "/permissions", permissions_xml(*subject, *grant, d, v), ca);
}

Status check_roles(const std::vector<std::string>& roles) {
  if (roles.empty()) return Error{"give at least one role"};
  for (const auto& r : roles)
    if (auto g = grant_for(r); !g) return Error{g.message()};
  return Status::Ok();
}

}  // namespace

SecurityFiles SecurityFiles::in_folder(const std::string& dir, const std::string& role) {
  const std::string rd = dir + "/" + role + "/";
  return {dir + "/ca.pem", rd + "cert.pem", rd + "key.pem", dir + "/ca.pem", dir + "/governance.p7s",
          rd + "permissions.p7s"};
}

Status SecurityFiles::check(std::int64_t now) const {
  std::string text[6];
  const std::string* paths[6] = {&identity_ca, &certificate, &private_key, &permissions_ca, &governance, &permissions};
  for (int i = 0; i < 6; ++i) {
    auto t = read_text(*paths[i]);
    if (!t) return Error{"security file " + t.message()};
    text[i] = std::move(*t);
  }
  const auto bad = [](const std::string& path, const std::string& why) { return Error{"security file " + path + ": " + why}; };
  for (int i : {0, 3})
    if (Status st = verify_certificate(text[i], text[i], now); !st) return bad(*paths[i], "the CA certificate: " + st.message());
  if (Status st = verify_certificate(text[1], text[0], now); !st)
    return bad(certificate, st.message() + " (CA " + identity_ca + ")");
  if (Status st = verify_key_pair(text[1], text[2]); !st) return bad(private_key, st.message() + " (" + certificate + ")");
  if (auto g = verify_smime(text[4], text[3]); !g) return bad(governance, g.message() + " (CA " + permissions_ca + ")");
  auto p = verify_smime(text[5], text[3]);
  if (!p) return bad(permissions, p.message() + " (CA " + permissions_ca + ")");
  auto subject = subject_name(text[1]);
  if (!subject) return bad(certificate, subject.message());
  auto v = permissions_validity(*p, *subject);
  if (!v) return bad(permissions, v.message() + " (" + certificate + ")");
  if (now < v->not_before) return bad(permissions, "its grant is not valid before " + utc_text(v->not_before));
  if (now >= v->not_after) return bad(permissions, "its grant expired on " + utc_text(v->not_after));
  return Status::Ok();
}

Status init_folder(const std::string& dir, const InitOptions& o, std::int64_t now) {
  if (Status st = check_roles(o.roles); !st) return st;
  if (o.days < 1 || o.ca_days < o.days) return Error{"days must be >= 1 and ca_days >= days"};
  if (std::filesystem::exists(dir + "/ca.pem") || std::filesystem::exists(dir + "/ca_key.pem"))
    return Error{dir + " already holds a CA (ca.pem): give a new folder, or renew its roles (rdip security renew)"};
  if (Status st = make_folder(dir); !st) return st;
  auto ca = make_ca("rdip-ca", {now - 60, now + o.ca_days * kDay});
  if (!ca) return Error{ca.message()};
  if (Status st = write_secret(dir + "/ca_key.pem", ca->private_key); !st) return st;
  if (Status st = write_text_atomically(dir + "/ca.pem", ca->certificate); !st) return st;
  if (Status st = write_signed(dir + "/governance", governance_xml(o.domains), *ca); !st) return st;
  for (const auto& r : o.roles)
    if (Status st = issue_role(dir, r, *ca, {now - 60, now + o.days * kDay}, o.domains); !st) return st;
  return Status::Ok();
}

Status renew_roles(const std::string& dir, const std::vector<std::string>& roles, int days, DomainRange domains,
                   std::int64_t now) {
  if (Status st = check_roles(roles); !st) return st;
  if (days < 1) return Error{"days must be >= 1"};
  auto cert = read_text(dir + "/ca.pem");
  if (!cert) return Error{cert.message()};
  auto key = read_text(dir + "/ca_key.pem");
  if (!key) return Error{key.message()};
  const KeyPair ca{*cert, *key};
  if (Status st = verify_key_pair(ca.certificate, ca.private_key); !st) return Error{dir + "/ca_key.pem: " + st.message()};
  if (Status st = verify_certificate(ca.certificate, ca.certificate, now); !st) return Error{dir + "/ca.pem: " + st.message()};
  for (const auto& r : roles)
    if (Status st = issue_role(dir, r, ca, {now - 60, now + days * kDay}, domains); !st) return st;
  return Status::Ok();
}

}  // namespace rdip::security
