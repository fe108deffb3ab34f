#include "plane_argv.h"

#include <algorithm>

#include "cli/tqc_options.h"
#include "core/format.h"

namespace rdip::cli {

std::vector<std::string> learner_args(const PlaneLaunch& l) {
  // Real-valued options reach the services as the exact values given (std::to_string keeps six
  // decimals: 4e-7 became 0.000000).
  std::vector<std::string> a = {"--run-dir", l.run_dir, "--ep-encoding", l.env.ep_encoding, "--rate-scale",
                                format_number(l.env.rate_scale, 17), "--seed", std::to_string(l.seed)};
  const std::vector<std::string> tqc = tqc_argv(l.tqc);
  a.insert(a.end(), tqc.begin(), tqc.end());
  a.insert(a.end(), {"--publish-every", std::to_string(l.publish_every), "--checkpoint-every",
                     format_number(std::min(l.checkpoint_every, kLearnerCheckpointMaxS), 17), "--total-steps",
                     std::to_string(l.steps)});
  if (l.resume) a.push_back("--resume");
  if (l.candidate_every > 0) a.insert(a.end(), {"--candidate-every", std::to_string(l.candidate_every)});
  if (l.update_threads > 1) a.insert(a.end(), {"--update-threads", std::to_string(l.update_threads)});
  return a;
}

}  // namespace rdip::cli
