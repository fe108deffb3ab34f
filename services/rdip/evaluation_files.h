// rdip evaluate's files for one evaluation, in a folder: report.json (eval::to_json), matrix.csv
// and heatmap.png, and per robustness condition matrix_NAME.csv and heatmap_NAME.png. rdip
// evaluate --out-dir and rdip make-policy's report write them.
#pragma once

#include <string>
#include <vector>

#include "core/result.h"
#include "eval/evaluator.h"

namespace rdip::cli {

// Makes `dir` and writes the files there, removing an earlier run's per-condition files (the
// folder holds one run's report). A missing gnuplot is a warning on stderr naming `who`.
// Errors: the folder or a file cannot be written.
Status write_evaluation_files(const std::string& dir, const eval::EvalReport& report, const eval::EvalOptions& o,
                              const std::string& policy_path, const std::vector<eval::ConditionReport>& robust,
                              const std::string& who);

}  // namespace rdip::cli
