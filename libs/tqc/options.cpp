#include "tqc/options.h"
#include "core/check_range.h"
#include "core/format.h"

#include <cmath>

namespace rdip::tqc {

std::vector<std::string> TqcOptions::validate() const {
  std::vector<std::string> p;
  auto in_open_unit = [&](const char* name, float v, bool allow_one) {
    if (!(v > 0.0f) || !(allow_one ? v <= 1.0f : v < 1.0f))
      p.push_back(std::string(name) + " must be in (0, " + (allow_one ? "1]" : "1)") + ", got " + std::to_string(v));
  };
  check_range(p, "obs_size", obs_size, 1, kMaxLayerSize);
  check_range(p, "act_size", act_size, 1, kMaxLayerSize);
  check_range(p, "n_critics", n_critics, 1, kMaxCritics);
  check_range(p, "n_quantiles", n_quantiles, 1, kMaxQuantiles);
  check_range(p, "batch_size", batch_size, 1, kMaxBatch);
  if (quantiles_to_drop < 0 || quantiles_to_drop >= n_quantiles)
    p.push_back("quantiles_to_drop must be in [0, n_quantiles), got " + std::to_string(quantiles_to_drop));
  if (actor_hidden.empty()) p.push_back("actor_hidden must list at least one layer size");
  if (critic_hidden.empty()) p.push_back("critic_hidden must list at least one layer size");
  for (int h : actor_hidden) check_range(p, "actor_hidden sizes", h, 1, kMaxLayerSize);
  for (int h : critic_hidden) check_range(p, "critic_hidden sizes", h, 1, kMaxLayerSize);
  for (auto [name, layers] : {std::pair{"actor_hidden", actor_hidden.size()}, {"critic_hidden", critic_hidden.size()}})
    if (layers > static_cast<std::size_t>(kMaxHiddenLayers))
      p.push_back(std::string(name) + " must list at most " + std::to_string(kMaxHiddenLayers) + " layers, got " +
                  std::to_string(layers));
  for (auto [name, lr] : {std::pair{"actor_lr", actor_lr}, {"critic_lr", critic_lr}, {"alpha_lr", alpha_lr}})
    if (!(lr > 0.0f) || !std::isfinite(lr)) p.push_back(std::string(name) + " must be > 0, got " + format_number(lr));
  in_open_unit("gamma", gamma, false);
  in_open_unit("tau", tau, true);
  if (!(initial_alpha > 0.0f) || !std::isfinite(initial_alpha))
    p.push_back("initial_alpha must be > 0, got " + std::to_string(initial_alpha));
  if (!std::isfinite(target_entropy)) p.push_back("target_entropy must be finite");
  if (!(log_std_min < log_std_max)) p.push_back("log_std_min must be < log_std_max");
  if (!(bc_weight >= 0.0f) || !std::isfinite(bc_weight)) p.push_back(std::string("bc_weight must be >= 0, got ") + std::to_string(bc_weight));
  return p;
}

}  // namespace rdip::tqc
