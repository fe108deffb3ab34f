// The demonstrations teacher of `rdip-lab demos`: the deployed controller (a policy, with the LQR
// catch when asked) refined by the MPPI planner (mpc/mppi.h) with the policy as its prior, run on
// the training environment's episodes; every transition goes to a trainer::Demos in the policy's
// observation encoding. Where the catch is on, the LQR acts as it does in `rdip train
// --lqr-catch` (no planning there). Every episode is also run by the prior alone from the same
// start, so the two mean returns compare on the same episodes. The planner plans with the exact model and state: the
// teacher is an offline tool, not a controller for the rig.
//
// With env's deployed path (encoders, latency_steps), the deployed controller, the paired run
// and the prior in the planner's rollouts act on what the encoders report (the catch too), late
// by the latency; the planner starts from the exact state; each label is stored beside the
// observation the policy had (the measured one).
//
// With label_only (DAgger, Ross et al. 2011): the deployed controller itself acts and the
// planner only labels each state it visits with the action it would have taken there; the file
// is then labels on the student's own states (trainer::Demos::labels_only), for `rdip-lab distill`.
// Either way a transition's label is the planner's action, or where the catch is on, the
// policy's own action (which the LQR overrode: there is nothing for the policy to learn).
//
// With kind kDeployed there is no planner: the label is the deployed controller's action itself
// (the policy, or the LQR where the catch is on), the teacher for a policy that is the whole
// controller alone (distilling the catch into the network, so that the exported file and its
// ONNX graph need no LQR beside them). Given a student, the student alone acts and the deployed
// controller labels its states (DAgger again; labels_only); without one, the deployed controller
// acts. The paired return is then the deployed controller's. Without lqr_catch the deployed
// controller is the policy alone (the controller service's --no-fallback): its own transitions,
// e.g. for behaviour cloning toward the policy itself in `rdip train --demos --bc-weight`.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "control/policy_controller.h"
#include "core/result.h"
#include "env/options.h"
#include "mpc/mppi.h"
#include "policy/policy.h"
#include "trainer/demos.h"

namespace rdip::mpc {

enum class TeacherKind { kPlanner, kDeployed };

struct TeacherOptions {
  TeacherKind kind = TeacherKind::kPlanner;
  env::EnvOptions env;  // starts, episode length, seed, physics, limits (encoding: the policy's)
  MppiOptions mppi;
  bool lqr_catch = false;
  control::PolicyControllerOptions catch_options;
  std::int64_t steps = 100'000;  // transitions to add (a non-finite step adds none)
  bool label_only = false;       // the deployed controller acts; the planner labels (see above)
  bool fresh_plans = false;      // forget the plan before every step: each label a function of
                                 // the state (and the noise), not of the episode's earlier plans

  // Every problem, naming the field (kDeployed takes neither label_only nor fresh_plans, which
  // are the planner's); empty when valid. teach() checks it.
  std::vector<std::string> validate() const;
};

struct TeacherProgress {
  std::int64_t steps = 0, episodes = 0;
  double mean_return = 0;        // of the episodes finished so far (0 before the first)
  double prior_mean_return = 0;  // the prior alone (policy, and catch) from the same starts
                                 // (when the prior itself acted, its episodes: the same); with
                                 // param_spread the paired run draws its own parameters
};

// Runs until o.steps transitions were added to `out` or `stop`; `on_episode` after every
// finished episode. `out` must be empty or from the same environment (trainer::Demos::mismatch;
// it is appended to).
// `student` (kind kDeployed only; null: none) must have the policy's observation and action form.
// Errors: invalid options, a policy that does not fit the environment, `out` in another encoding.
Result<TeacherProgress> teach(policy::Policy& policy, const TeacherOptions& o, trainer::Demos& out,
                              const std::atomic<bool>& stop,
                              const std::function<void(const TeacherProgress&)>& on_episode = {},
                              policy::Policy* student = nullptr);

}  // namespace rdip::mpc
