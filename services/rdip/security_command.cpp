#include "security_command.h"

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "cli/cli.h"
#include "core/binary_io.h"
#include "security/files.h"
#include "security/pki.h"

namespace rdip::cli {
namespace {

constexpr const char* kWho = "rdip security";

struct SecurityArgs {
  std::string dir;
  std::vector<std::string> roles;
  int days = 365;
  int ca_days = 3650;
  std::string domains = "0-230";
};

Result<security::DomainRange> parse_domains(const std::string& s) {
  security::DomainRange d;
  char tail = 0;
  if (std::sscanf(s.c_str(), "%d-%d%c", &d.min, &d.max, &tail) != 2 || d.min < 0 || d.max > 230 || d.min > d.max)
    return Error{"--domains must be MIN-MAX within 0-230, got '" + s + "'"};
  return d;
}

// `roles_default`: what an omitted --roles means; nullptr: --roles is required.
void add_common(CLI::App* c, SecurityArgs& a, const char* roles_default) {
  c->add_option("dir", a.dir, "The security folder")->required();
  auto* roles = c->add_option("--roles", a.roles, std::string("Roles, comma-separated: KIND or KIND-SUFFIX, KIND one of ") +
                                                      "bridge, controller, runner, recorder, observer, rig (the real-time "
                                                      "plane), worker, buffer, learner, monitor (the training plane); or "
                                                      "the groups realtime, training, all" +
                                                      (roles_default ? std::string(" (default: ") + roles_default + ")" : ""))
                    ->delimiter(',');
  if (!roles_default) roles->required();
  c->add_option("--days", a.days, "Validity of the roles' certificates and permissions [days]")
      ->capture_default_str()
      ->check(in_range(1, 36500));
  c->add_option("--domains", a.domains, "DDS domains the governance and permissions cover, MIN-MAX")->capture_default_str();
}

int run_init(const SecurityArgs& a) {
  auto d = parse_domains(a.domains);
  if (!d) return report_error(kWho, d.message()), kBadInput;
  security::InitOptions o{security::expand_roles(a.roles), a.days, a.ca_days, *d};
  if (Status st = security::init_folder(a.dir, o, std::time(nullptr)); !st) return report_error(kWho, st.message()), kBadInput;
  std::printf("%s: CA, governance and %zu roles in %s (roles valid %d days, the CA %d days)\n", kWho, o.roles.size(),
              a.dir.c_str(), a.days, a.ca_days);
  return kOk;
}

int run_renew(const SecurityArgs& a) {
  auto d = parse_domains(a.domains);
  if (!d) return report_error(kWho, d.message()), kBadInput;
  const std::vector<std::string> roles = security::expand_roles(a.roles);
  if (Status st = security::renew_roles(a.dir, roles, a.days, *d, std::time(nullptr)); !st)
    return report_error(kWho, st.message()), kBadInput;
  std::printf("%s: renewed %zu roles in %s for %d days\n", kWho, roles.size(), a.dir.c_str(), a.days);
  return kOk;
}

// Every role folder (or the --roles given): its files checked now, and when its certificate ends.
int run_check(const SecurityArgs& a) {
  std::vector<std::string> roles = a.roles.empty() ? a.roles : security::expand_roles(a.roles);
  if (roles.empty()) {
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(a.dir, ec))
      if (e.is_directory() && std::filesystem::exists(e.path() / "cert.pem")) roles.push_back(e.path().filename());
    std::sort(roles.begin(), roles.end());
    if (roles.empty()) return report_error(kWho, a.dir + " holds no role folder (ROLE/cert.pem)"), kBadInput;
  }
  const std::int64_t now = std::time(nullptr);
  int bad = 0;
  for (const auto& r : roles) {
    const auto f = security::SecurityFiles::in_folder(a.dir, r);
    if (Status st = f.check(now); !st) {
      report_error(kWho, r + ": " + st.message());
      ++bad;
      continue;
    }
    auto text = read_file(f.certificate);
    auto v = security::certificate_validity(std::string(text->begin(), text->end()));
    std::printf("%s: ok, valid until %s (%.0f days)\n", r.c_str(), security::utc_text(v->not_after).c_str(),
                static_cast<double>(v->not_after - now) / 86400.0);
  }
  return bad ? kBadInput : kOk;
}

}  // namespace

void add_security_command(CLI::App& app, int& exit_code) {
  CLI::App* s = app.add_subcommand("security", "DDS-Security files of both planes (docs/security.md)");
  s->require_subcommand(1);
  auto a = std::make_shared<SecurityArgs>();
  CLI::App* init = s->add_subcommand("init", "Make a CA, the governance and each role's certificate, key and permissions");
  add_common(init, *a, "all");
  init->add_option("--ca-days", a->ca_days, "Validity of the CA [days]")->capture_default_str()->check(in_range(1, 36500));
  init->callback([a, &exit_code] { exit_code = run_init(*a); });
  CLI::App* renew = s->add_subcommand("renew", "Rotate roles: new keys, certificates and permissions from the same CA");
  add_common(renew, *a, nullptr);
  renew->callback([a, &exit_code] { exit_code = run_renew(*a); });
  CLI::App* check = s->add_subcommand("check", "Check the roles' files (all role folders unless --roles)");
  add_common(check, *a, "every role folder in DIR");
  check->callback([a, &exit_code] { exit_code = run_check(*a); });
}

}  // namespace rdip::cli
