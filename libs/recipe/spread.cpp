#include "recipe/spread.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "core/format.h"
#include "model/params.h"

namespace rdip::recipe {

Result<FieldSpread> spread_from_identify_report(const std::string& path, const SpreadRule& rule) {
  std::ifstream in(path);
  if (!in) return Error{"cannot read the identify report '" + path + "'"};
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded()) return Error{path + ": not JSON (an rdip identify --report file is)"};
  if (!j.is_object() || !j.contains("parameters") || !j["parameters"].is_array())
    return Error{path + ": no \"parameters\" list (not an rdip identify --report file)"};
  const auto& fields = model::param_fields();
  FieldSpread s{};
  for (std::size_t k = 0; k < fields.size(); ++k) s[k] = fields[k].kind == model::FieldKind::kGravity ? 0 : rule.base;
  for (const nlohmann::json& p : j["parameters"]) {
    if (!p.is_object() || !p.contains("name") || !p["name"].is_string())
      return Error{path + ": a \"parameters\" entry without a \"name\""};
    const std::string name = p["name"].get<std::string>();
    const auto it = std::find_if(fields.begin(), fields.end(), [&](const model::FieldInfo& f) { return f.name == name; });
    if (it == fields.end()) return Error{path + ": unknown parameter \"" + name + "\""};
    const std::size_t k = static_cast<std::size_t>(it - fields.begin());
    if (it->kind == model::FieldKind::kGravity || !p.contains("relative_std")) continue;  // not fitted: base
    const nlohmann::json& r = p["relative_std"];
    // identify writes an undetermined parameter's infinite error as a string or null.
    const bool finite = r.is_number() && std::isfinite(r.get<double>());
    if (finite && r.get<double>() < 0) return Error{path + ": " + name + ": relative_std must be >= 0"};
    const bool determined = p.contains("determined") && p["determined"].is_boolean() && p["determined"].get<bool>() && finite;
    const double spread = determined ? std::max(rule.base, rule.std_factor * r.get<double>()) : rule.undetermined;
    s[k] = std::min(rule.at_most, spread);
  }
  return s;
}

std::string wider_than(const FieldSpread& s, double base) {
  std::string out;
  const auto& fields = model::param_fields();
  for (std::size_t k = 0; k < fields.size(); ++k)
    if (s[k] > base)
      out += (out.empty() ? "" : ", ") + std::string(fields[k].name) + " +-" + format_number(100 * s[k], 3) + " %";
  return out;
}

}  // namespace rdip::recipe
