#include "recipe/report.h"

#include "policy/onnx.h"
#include "recipe/stages.h"

namespace rdip::recipe {

namespace {

Result<Evaluation> evaluate_both_ways(policy::Policy& p, const RecipeOptions& o, bool deployed) {
  Evaluation e;
  e.options = evaluation_options(o.params, o.bar, deployed, kReportSeed);
  auto r = eval::evaluate(p, e.options);
  if (!r) return Error{r.message()};
  e.report = *r;
  std::vector<eval::Condition> conditions = eval::robustness_conditions(e.options.env);
  for (eval::Condition& k : conditions)  // the bar's spread (issue 7's list has +-10 %)
    if (k.param_spread > 0) k.param_spread = o.bar.spread;
  auto robust = eval::evaluate_robustness(p, e.options, conditions);
  if (!robust) return Error{robust.message()};
  e.robustness = *robust;
  return e;
}

}  // namespace

Result<FinalReport> final_report(policy::Policy& p, const RecipeOptions& o) {
  FinalReport f;
  auto alone = evaluate_both_ways(p, o, false);
  if (!alone) return Error{"the policy alone: " + alone.message()};
  auto deployed = evaluate_both_ways(p, o, true);
  if (!deployed) return Error{"the deployed controller: " + deployed.message()};
  f.alone = *alone, f.deployed = *deployed;
  f.score.alone_cell = f.alone.report.worst_cell_rate();
  f.score.alone_reward = f.alone.report.mean_reward;
  f.score.deployed_cell = f.deployed.report.worst_cell_rate();
  f.score.deployed_reward = f.deployed.report.mean_reward;
  for (const eval::ConditionReport& k : f.deployed.robustness)
    if (k.condition.name == "params10") f.score.spread_cell = k.report.worst_cell_rate();
  return f;
}

Result<FinalReport> write_report(Context& c, const Candidate& best) {
  auto p = policy::Policy::load(c.path(best.file));
  if (!p) return Error{p.message()};
  if (auto s = p->save(c.path("policy.rdpol")); !s) return Error{s.message()};
  if (auto s = policy::export_onnx(*p, c.path("policy.onnx")); !s) return Error{s.message()};
  auto f = final_report(*p, c.o);
  if (!f) return Error{f.message()};
  c.log("report: " + best.file + " as policy.rdpol and policy.onnx; on the report's seed " + f->score.line() +
        (f->score.meets(c.o.bar) ? " (meets the bar)" : " (below the bar)"));
  return f;
}

}  // namespace rdip::recipe
