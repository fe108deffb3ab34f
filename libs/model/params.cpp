#include "model/params.h"

#include "core/format.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace rdip::model {

const std::array<FieldInfo, 19>& param_fields() {
  using K = FieldKind;
  static const std::array<FieldInfo, 19> fields{{
      {"M1", &Params::M1, K::kMass, "kg"},         {"M2", &Params::M2, K::kMass, "kg"},
      {"Ixx1", &Params::Ixx1, K::kMoment, "kg m^2"}, {"Ixx2", &Params::Ixx2, K::kMoment, "kg m^2"},
      {"Iyy1", &Params::Iyy1, K::kMoment, "kg m^2"}, {"Iyy2", &Params::Iyy2, K::kMoment, "kg m^2"},
      {"Izz1", &Params::Izz1, K::kMoment, "kg m^2"}, {"Izz2", &Params::Izz2, K::kMoment, "kg m^2"},
      {"Ixz1", &Params::Ixz1, K::kProduct, "kg m^2"}, {"Ixz2", &Params::Ixz2, K::kProduct, "kg m^2"},
      {"l1", &Params::l1, K::kLength, "m"},        {"l2", &Params::l2, K::kLength, "m"},
      {"L1", &Params::L1, K::kLength, "m"},        {"R1", &Params::R1, K::kLength, "m"},
      {"r1", &Params::r1, K::kLength, "m"},        {"r2", &Params::r2, K::kLength, "m"},
      {"c1", &Params::c1, K::kDamping, "N m s/rad"}, {"c2", &Params::c2, K::kDamping, "N m s/rad"},
      {"g", &Params::g, K::kGravity, "m/s^2"},
  }};
  return fields;
}

const FieldInfo* find_field(std::string_view name) {
  for (const auto& f : param_fields())
    if (f.name == name) return &f;
  return nullptr;
}

namespace {

// Full precision: to_yaml's text reads back as the same double.
std::string fmt(double v) { return format_number(v, 17); }

std::string known_names() {
  std::string s;
  for (const auto& f : param_fields()) s += (s.empty() ? "" : ", ") + std::string(f.name);
  return s;
}

bool parse_double(std::string_view text, double& out) {
  while (!text.empty() && text.front() == ' ') text.remove_prefix(1);
  while (!text.empty() && text.back() == ' ') text.remove_suffix(1);
  if (text.empty()) return false;
  const char* end = text.data() + text.size();
  auto [ptr, ec] = std::from_chars(text.data(), end, out);
  return ec == std::errc() && ptr == end;
}

}  // namespace

std::vector<std::string> validate(const Params& p) {
  std::vector<std::string> problems;
  for (const auto& f : param_fields()) {
    const double v = p.*f.member;
    const std::string name(f.name);
    if (!std::isfinite(v)) {
      problems.push_back(name + " must be finite, got " + fmt(v));
      continue;
    }
    switch (f.kind) {
      case FieldKind::kMass:
      case FieldKind::kMoment:
      case FieldKind::kLength:
      case FieldKind::kGravity:
        if (v <= 0) problems.push_back(name + " must be > 0 " + std::string(f.unit) + ", got " + fmt(v));
        break;
      case FieldKind::kDamping:
        if (v < 0) problems.push_back(name + " must be >= 0 " + std::string(f.unit) + ", got " + fmt(v));
        break;
      case FieldKind::kProduct:
        break;
    }
  }
  if (problems.empty()) {
    const Coefficients h = coefficients(p);
    if (!(h.h3 * h.h6 > h.h4 * h.h4))
      problems.push_back("mass matrix not positive definite: need (Ixx1 + M1 l1^2 + M2 L1^2)(Ixx2 + M2 l2^2) > (M2 L1 l2)^2");
  }
  return problems;
}

Result<Params> parse_params_yaml(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    return Error{source + ": not valid YAML: " + e.msg + " (line " + std::to_string(e.mark.line + 1) + ")"};
  }
  Params p;
  if (root.IsNull()) return p;
  if (!root.IsMap()) return Error{source + ": expected a map of parameter names to numbers"};
  std::vector<std::string> seen;
  for (const auto& kv : root) {
    const std::string key = kv.first.Scalar();
    const FieldInfo* f = find_field(key);
    if (!f) return Error{source + ": unknown parameter '" + key + "' (known: " + known_names() + ")"};
    if (std::find(seen.begin(), seen.end(), key) != seen.end())
      return Error{source + ": parameter '" + key + "' is given twice"};
    seen.push_back(key);
    if (!kv.second.IsScalar()) return Error{source + ": parameter '" + key + "' must be a number"};
    double v;
    if (!parse_double(kv.second.Scalar(), v))
      return Error{source + ": parameter '" + key + "' must be a number, got '" + kv.second.Scalar() + "'"};
    p.*f->member = v;
  }
  auto problems = validate(p);
  if (!problems.empty()) return Error{source + ": " + join_problems(problems)};
  return p;
}

Result<Params> load_params_yaml(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return Error{"parameter file '" + path + "' is a folder"};
  std::ifstream in(path);
  if (!in) return Error{"cannot read parameter file '" + path + "': " + std::strerror(errno)};
  std::stringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return Error{"cannot read parameter file '" + path + "'"};
  // An empty file would silently mean Table 2: a file given is meant to say something.
  if (ss.str().find_first_not_of(" \t\r\n") == std::string::npos)
    return Error{"parameter file '" + path + "' is empty (leave --params out for Table 2)"};
  return parse_params_yaml(ss.str(), path);
}

Status set_param(Params& p, std::string_view assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string_view::npos)
    return Error{"--set expects NAME=VALUE, got '" + std::string(assignment) + "'"};
  const std::string_view name = assignment.substr(0, eq);
  const FieldInfo* f = find_field(name);
  if (!f) return Error{"unknown parameter '" + std::string(name) + "' (known: " + known_names() + ")"};
  double v;
  if (!parse_double(assignment.substr(eq + 1), v))
    return Error{"parameter '" + std::string(name) + "' must be a number, got '" +
                 std::string(assignment.substr(eq + 1)) + "'"};
  p.*f->member = v;
  return Status::Ok();
}

Result<Params> params_from_options(const std::string& path, const std::vector<std::string>& sets,
                                   const Params& base) {
  Params p = base;
  if (!path.empty()) {
    auto loaded = load_params_yaml(path);
    if (!loaded) return loaded;
    p = *loaded;
  }
  for (const std::string& assignment : sets)
    if (Status st = set_param(p, assignment); !st) return Error{st.message()};
  return p;
}

std::string to_yaml(const Params& p) {
  std::string out = "# RDIP parameters (SI units), names as in the paper's Table 2\n";
  for (const auto& f : param_fields())
    out += std::string(f.name) + ": " + fmt(p.*f.member) + "  # " + std::string(f.unit) + "\n";
  return out;
}

Coefficients coefficients(const Params& p) {
  Coefficients h{};
  h.h1 = p.M1 * p.l1 * p.r1 + p.M2 * p.L1 * (p.R1 + p.r2) - p.Ixz1;
  h.h2 = p.M2 * p.l2 * (p.R1 + p.r2) - p.Ixz2;
  h.h3 = p.Ixx1 + p.M1 * p.l1 * p.l1 + p.M2 * p.L1 * p.L1;
  h.h4 = p.M2 * p.L1 * p.l2;
  h.h5 = p.g * (p.M1 * p.l1 + p.M2 * p.L1);
  h.h6 = p.Ixx2 + p.M2 * p.l2 * p.l2;
  h.h7 = p.M2 * p.g * p.l2;
  h.h8 = p.M1 * p.l1 * p.l1 + p.M2 * p.L1 * p.L1 + p.Iyy1 - p.Izz1;
  h.h9 = p.M2 * p.l2 * p.l2 + p.Iyy2 - p.Izz2;
  h.c1 = p.c1;
  h.c2 = p.c2;
  return h;
}

}  // namespace rdip::model
