// The evaluation's report.json (to_json), through nlohmann-json (core/json_write.h). Each number
// keeps the rounding it has always had — rates and reward factors to 4 decimals, settle times to
// 3, rewards to 2, options to 6 significant digits (printf's %g), parameters to 10 — and is
// written in its shortest form (1.0 for 1.0000).
#include <cmath>
#include <string>

#include "core/format.h"
#include "core/json_write.h"
#include "eval/evaluator.h"

namespace rdip::eval {

namespace {

double g(double v) { return significant(v, 6); }  // as printf's %g

// [[v, v, v, v], ...] (4 x 4) or [[a, b], ...] (4 x 2): `value` of each cell to `places`
// decimals, null where it is NaN (a settle time without a success).
template <std::size_t Cols, typename Value>
Json cell_rows(const std::array<std::array<Cell, Cols>, 4>& cells, int places, Value value) {
  Json rows = Json::array();
  for (int i = 0; i < 4; ++i) {
    Json row = Json::array();
    for (std::size_t j = 0; j < Cols; ++j) {
      const double v = value(cells[i][j]);
      row.push_back(std::isnan(v) ? Json(nullptr) : Json(decimals(v, places)));
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

// Success rates of a matrix or of recovery.
template <std::size_t Cols>
Json rate_rows(const std::array<std::array<Cell, Cols>, 4>& cells) {
  return cell_rows(cells, 4, [](const Cell& c) { return c.rate(); });
}

// The fields of `p` that differ from Table 2, by name; null when none (a report on Table 2 has
// no such entry and reads as it always has).
Json params_off_table2(const model::Params& p) {
  const model::Params table2;
  Json fields = Json::object();
  for (const model::FieldInfo& f : model::param_fields())
    if (p.*f.member != table2.*f.member) fields[std::string(f.name)] = significant(p.*f.member, 10);
  return fields.empty() ? Json(nullptr) : fields;
}

// The deployed-path options an evaluation ran under, as members of `out`.
void add_deployed_path(Json& out, const env::Encoders& e, int latency_steps, double dt, double spread) {
  out["encoder_counts"] = {e.counts_theta, e.counts_alpha, e.counts_beta};
  out["rate_window"] = e.rate_window;
  out["latency_ms"] = g(latency_steps * dt * 1e3);
  out["param_spread"] = g(spread);
  out["rates"] = env::rate_estimate_name(e.rates);
  if (e.rates == env::RateEstimate::kObserver) {
    out["observer_bandwidth"] = significant(e.observer.bandwidth, 10);
    out["observer_rest_bandwidth"] = significant(e.observer.rest_bandwidth, 10);  // quiet holds (issue 26)
    out["observer_dead_zone"] = significant(e.observer.dead_zone, 10);
    out["observer_fast_counts"] = significant(e.observer.fast_counts, 10);
    out["observer_fast_hold"] = significant(e.observer.fast_hold, 10);
    out["observer_rest_arm_speed"] = significant(e.observer.rest_arm_speed, 10);
  }
}

Json numbers(const double* v, std::size_t n) {
  Json a = Json::array();
  for (std::size_t i = 0; i < n; ++i) a.push_back(decimals(v[i], 4));
  return a;
}

constexpr int kPaperBlock = 10;         // the paper averages every 10 episodes (Fig. 6)
constexpr double kPaperReward = 897.0;  // and stopped training when that average reached 897

Json breakdown_json(const RewardBreakdown& b, double hold_s) {
  // Eq. (16)'s factors in RewardFactors' order, as both factor entries name them.
  const Json names = {"u", "theta", "alpha", "beta", "dtheta", "dalpha", "dbeta"};
  Json s;
  s["terminated_episodes"] = b.terminated;
  s["final_s"] = g(hold_s);
  s["final_reward_per_step"] = decimals(b.final_reward, 4);
  s["per_second_reward_per_step"] = numbers(b.per_second.data(), b.per_second.size());
  Json per_second_means = Json::array();
  for (const auto& f : b.per_second_factors) per_second_means.push_back(numbers(f.data(), 7));
  s["per_second_factors"] = {{"names", names}, {"means", per_second_means}};
  s["final_factors"] = {{"names", names}, {"means", numbers(b.final_factors.data(), 7)}};
  s["return_by_target"] = numbers(b.return_by_target.data(), 4);
  s["episodes_by_target"] = b.episodes_by_target;
  if (auto m = block_means(b.episode_returns, kPaperBlock, kPaperReward)) {
    s["episode_return_std"] = decimals(m->episode_std, 2);
    Json paper;
    paper["block_episodes"] = kPaperBlock;
    paper["blocks"] = m->blocks;
    paper["max_block_mean"] = decimals(m->max_mean, 2);
    paper["share_of_blocks_at_least_" + format_number(kPaperReward, 6)] = decimals(m->share_at_least, 4);
    s["paper_statistic"] = std::move(paper);
  }
  return s;
}

}  // namespace

std::string to_json(const EvalReport& report, const EvalOptions& o, const std::string& policy_path,
                    const std::vector<ConditionReport>& robustness) {
  const EvalReport& r = report;
  Json s;
  s["policy"] = policy_path;
  s["success_rule"] = {{"angle_tol_rad", g(o.tolerance.angle)},
                       {"rate_tol_rad_s", g(o.tolerance.rate)},
                       {"arm_speed_tol_rad_s", g(o.tolerance.arm_speed)},
                       {"horizon_s", g(o.horizon_s)},
                       {"hold_s", g(o.hold_s)},
                       {"start_angle_noise_rad", g(o.start_angle_noise)},
                       {"start_rate_noise_rad_s", g(o.start_rate_noise)}};
  Json deployed = Json::object();
  add_deployed_path(deployed, o.env.encoders, o.env.latency_steps, o.env.dt, o.env.param_spread);
  s["deployed_path"] = std::move(deployed);
  s["controller"] = o.lqr_catch ? "policy + LQR catch" : "policy";
  s["catch_rule"] = o.catch_options.rule == control::CatchRule::kLevel ? "level" : "box";
  s["catch_angle_rad"] = g(o.catch_options.catch_angle);
  s["catch_rate_rad_s"] = g(o.catch_options.catch_rate);
  s["catch_level"] = g(o.catch_options.catch_level);
  s["lqr_q"] = Json::array();
  for (const double q : o.lqr.q) s["lqr_q"].push_back(g(q));
  s["lqr_r"] = g(o.lqr.r);
  s["lqr_robust"] = g(o.lqr.robust_spread);  // 0: the classic LQR (control/robust_lqr.h)
  if (Json p = params_off_table2(o.env.params); !p.is_null()) s["plant_params_off_table2"] = std::move(p);
  if (o.lqr_catch || o.plan)
    if (Json p = params_off_table2(o.catch_options.lqr_model); !p.is_null()) s["controller_params_off_table2"] = std::move(p);
  if (o.plan) {
    s["planning"] = {{"samples", o.plan->samples},  {"horizon_steps", o.plan->horizon},
                     {"sigma", g(o.plan->sigma)},   {"temperature", g(o.plan->temperature)},
                     {"iterations", o.plan->iterations}, {"knot_steps", o.plan->knot_steps}};
  } else {
    s["planning"] = nullptr;
  }
  s["trials"] = o.trials;
  s["matrix"] = rate_rows(r.matrix);
  s["settle_median_s"] = cell_rows(r.matrix, 3, [](const Cell& c) { return c.settle_median_s(); });
  s["settle_max_s"] = cell_rows(r.matrix, 3, [](const Cell& c) { return c.settle_max_s(); });
  s["matrix_rows"] = "from EP0..EP3";
  s["matrix_cols"] = "to EP0..EP3";
  s["worst_transition"] = decimals(r.worst_transition_rate(), 4);
  s["worst_hold"] = decimals(r.worst_hold_rate(), 4);
  s["mean_reward"] = decimals(r.mean_reward, 2);
  s["reward_episodes"] = r.reward_episodes;
  s["reward_form"] = o.env.reward == env::RewardForm::kPrinted ? "printed" : "corrected";
  s["recovery"] = {{"impulse_dalpha", g(o.impulse_dalpha)},
                   {"impulse_dbeta", g(o.impulse_dbeta)},
                   {"impulse_spread", g(o.impulse_spread)},
                   {"recover_s", g(o.recover_s)},
                   {"rates", rate_rows(r.recovery)}};
  if (r.reward_episodes > 0) s["reward_breakdown"] = breakdown_json(r.reward_breakdown, o.hold_s);
  if (!robustness.empty()) {
    Json conditions = Json::array();
    for (const ConditionReport& cr : robustness) {
      Json c;
      c["name"] = cr.condition.name;
      c["label"] = cr.condition.label;
      add_deployed_path(c, cr.condition.encoders, cr.condition.latency_steps, o.env.dt, cr.condition.param_spread);
      c["matrix"] = rate_rows(cr.report.matrix);
      c["worst_transition"] = decimals(cr.report.worst_transition_rate(), 4);
      c["worst_hold"] = decimals(cr.report.worst_hold_rate(), 4);
      c["recovery_rates"] = rate_rows(cr.report.recovery);
      conditions.push_back(std::move(c));
    }
    s["robustness"] = {{"recovery_rates", "[EP][alpha', beta' impulse]"}, {"conditions", std::move(conditions)}};
  }
  return json_text(s) + "\n";
}

}  // namespace rdip::eval
