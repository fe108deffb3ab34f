#include "recipe/options.h"

#include <cmath>

#include "core/format.h"

namespace rdip::recipe {

namespace {

// "NAME must be in [lo, hi], got V" when v is outside (or not a number).
void in(std::vector<std::string>& p, const char* name, double v, double lo, double hi) {
  if (!(v >= lo && v <= hi))
    p.push_back(std::string(name) + " must be in [" + format_number(lo) + ", " + format_number(hi) + "], got " +
                format_number(v));
}

void prefixed(std::vector<std::string>& to, const std::string& prefix, const std::vector<std::string>& from) {
  for (const std::string& s : from) to.push_back(prefix + s);
}

}  // namespace

std::vector<std::string> Bar::validate() const {
  std::vector<std::string> p;
  in(p, "deployed_cell", deployed_cell, 0, 1);
  in(p, "alone_cell", alone_cell, 0, 1);
  in(p, "alone_reward", alone_reward, 0, 1000);
  in(p, "spread_cell", spread_cell, 0, 1);
  in(p, "spread", spread, 0, 0.5);
  in(p, "trials", trials, 1, 1000);
  in(p, "reward_episodes", reward_episodes, 1, 100'000);
  return p;
}

std::vector<std::string> TqcStage::validate() const {
  std::vector<std::string> p;
  in(p, "steps", static_cast<double>(steps), 1, 1e10);
  in(p, "candidate_every", static_cast<double>(candidate_every), 1, 1e10);
  in(p, "envs", envs, 1, 4096);
  in(p, "learners", learners, 1, 16);
  in(p, "updates_per_step", updates_per_step, 1e-6, 64);
  in(p, "learning_starts", static_cast<double>(learning_starts), 0, 1e10);
  in(p, "buffer", static_cast<double>(buffer), 256, 1 << 28);
  in(p, "start_at_equilibrium", start_at_equilibrium, 0, 1);
  in(p, "start_at_target", start_at_target, 0, 1);
  if (start_at_equilibrium + start_at_target > 1) p.push_back("start_at_equilibrium + start_at_target must be at most 1");
  in(p, "episode_steps", episode_steps, 1, 1'000'000);
  in(p, "catch_level", catch_level, 1e-6, 1e6);
  in(p, "teacher_cell", teacher_cell, 0, 1);
  in(p, "teacher_reward", teacher_reward, 0, 1000);
  if (!(checkpoint_every_s > 0)) p.push_back("checkpoint_every_s must be > 0, got " + format_number(checkpoint_every_s));
  // The last candidate is then at the last transition: a run that did them all is seen as done.
  if (candidate_every >= 1 && steps % candidate_every != 0)
    p.push_back("steps (" + std::to_string(steps) + ") must be a multiple of candidate_every (" +
                std::to_string(candidate_every) + ")");
  return p;
}

std::vector<std::string> DaggerStage::validate() const {
  std::vector<std::string> p;
  in(p, "rounds", rounds, 0, 1000);
  in(p, "fast_rounds", fast_rounds, 0, 1000);
  in(p, "robust_from", robust_from, 0, 1000);
  in(p, "labels", static_cast<double>(labels), 2, 1e8);
  in(p, "episode_steps", episode_steps, 1, 1'000'000);
  in(p, "spread", spread, 0, 0.5);
  return p;
}

std::vector<std::string> PlannerStage::validate() const {
  std::vector<std::string> p;
  in(p, "rounds", rounds, 0, 1000);
  in(p, "labels", static_cast<double>(labels), 2, 1e8);
  in(p, "episode_steps", episode_steps, 1, 1'000'000);
  in(p, "samples", samples, 2, 65536);
  in(p, "horizon", horizon, 1, 10'000);
  if (!(sigma > 0 && std::isfinite(sigma))) p.push_back("sigma must be > 0, got " + format_number(sigma));
  return p;
}

std::vector<std::string> EsStage::validate() const {
  std::vector<std::string> p;
  in(p, "iterations", iterations, 0, 1'000'000);
  in(p, "spread_iterations", spread_iterations, 0, 1'000'000);
  in(p, "extra_rounds", extra_rounds, 0, 1000);
  if (!(reward_margin >= 0 && reward_margin <= 1000)) p.push_back("reward_margin must be in [0, 1000], got " + format_number(reward_margin));
  in(p, "pairs", pairs, 1, 10'000);
  in(p, "episodes", episodes, 1, 100'000);
  in(p, "episode_steps", episode_steps, 1, 1'000'000);
  if (!(sigma > 0 && std::isfinite(sigma))) p.push_back("sigma must be > 0, got " + format_number(sigma));
  if (!(lr > 0 && std::isfinite(lr))) p.push_back("lr must be > 0, got " + format_number(lr));
  in(p, "validate_every", validate_every, 1, 1'000'000);
  in(p, "validate_episodes", validate_episodes, 1, 100'000);
  in(p, "spread", spread, 0, 0.5);
  return p;
}

std::vector<std::string> RecipeOptions::validate() const {
  std::vector<std::string> p;
  if (out_dir.empty()) p.push_back("out_dir must be given");
  if (auto e = model::validate(params); !e.empty()) prefixed(p, "params: ", e);
  in(p, "threads", threads, 1, 256);
  in(p, "budget_s", budget_s, 1, 30 * 86400.0);
  for (std::size_t k = 0; k < field_spread.size(); ++k)
    if (!(field_spread[k] >= 0 && field_spread[k] <= 0.5))
      p.push_back("field_spread of " + std::string(model::param_fields()[k].name) + " must be in [0, 0.5], got " +
                  format_number(field_spread[k]));
  prefixed(p, "bar: ", bar.validate());
  prefixed(p, "tqc: ", tqc.validate());
  prefixed(p, "dagger: ", dagger.validate());
  prefixed(p, "planner: ", planner.validate());
  prefixed(p, "es: ", es.validate());
  return p;
}

}  // namespace rdip::recipe
