// The recipe's last stage: the best candidate becomes out_dir/policy.rdpol and policy.onnx, and
// is evaluated as `rdip evaluate` does (the policy alone and the deployed controller, the matrix
// and recovery under the robustness conditions, the mean reward), on the plant's parameters and
// the report's seed (0, rdip evaluate's default; the candidates were chosen on another). The
// caller writes the evaluations out (the rdip command: rdip evaluate's files, in out_dir/report).
#pragma once

#include <vector>

#include "core/result.h"
#include "eval/evaluator.h"
#include "recipe/candidate.h"
#include "recipe/options.h"

namespace rdip::recipe {

struct Evaluation {
  eval::EvalOptions options;
  eval::EvalReport report;
  std::vector<eval::ConditionReport> robustness;
};

struct FinalReport {
  Evaluation alone, deployed;
  Score score;  // the bar's figures from them (the spread cell: the deployed controller's)
};

constexpr std::uint64_t kReportSeed = 0;

// The evaluation of `p` against the bar. Errors: the evaluator's.
Result<FinalReport> final_report(policy::Policy& p, const RecipeOptions& o);

struct Context;
struct Candidate;
// Copies the candidate to policy.rdpol, exports policy.onnx, evaluates it.
Result<FinalReport> write_report(Context& c, const Candidate& best);

}  // namespace rdip::recipe
