#include "replay/priority.h"

#include <algorithm>
#include <cmath>

#include "core/format.h"

namespace rdip::replay {

double PriorityOptions::beta(std::int64_t updates) const {
  const double f = static_cast<double>(std::max<std::int64_t>(updates, 0)) / static_cast<double>(beta_updates);
  return std::min(1.0, beta0 + (1.0 - beta0) * f);
}

std::vector<std::string> PriorityOptions::validate() const {
  std::vector<std::string> p;
  if (!(alpha >= 0 && alpha <= 1)) p.push_back("per_alpha must be in [0, 1], got " + format_number(alpha));
  if (!(beta0 >= 0 && beta0 <= 1)) p.push_back("per_beta must be in [0, 1], got " + format_number(beta0));
  if (beta_updates < 1) p.push_back("per_beta_updates must be >= 1, got " + std::to_string(beta_updates));
  if (!(eps > 0 && std::isfinite(eps))) p.push_back("per_eps must be > 0 and finite, got " + format_number(eps));
  return p;
}

}  // namespace rdip::replay
