#include "mpc/teacher.h"

#include <algorithm>
#include <vector>

#include "env/batch_env.h"
#include "mpc/planned_controller.h"

namespace rdip::mpc {

std::vector<std::string> TeacherOptions::validate() const {
  std::vector<std::string> p;
  if (steps < 1) p.push_back("steps must be >= 1, got " + std::to_string(steps));
  if (kind == TeacherKind::kDeployed) {
    if (label_only) p.push_back("label_only is the planner's (the deployed teacher labels a student's states instead)");
    if (fresh_plans) p.push_back("fresh_plans is the planner's (the deployed teacher does not plan)");
  }
  if (lqr_catch)
    for (const std::string& c : catch_options.validate()) p.push_back("catch options: " + c);
  return p;
}

Result<TeacherProgress> teach(policy::Policy& policy, const TeacherOptions& o, trainer::Demos& out,
                              const std::atomic<bool>& stop,
                              const std::function<void(const TeacherProgress&)>& on_episode,
                              policy::Policy* student) {
  const bool deployed_kind = o.kind == TeacherKind::kDeployed;
  if (auto p = o.validate(); !p.empty()) return Error{join_problems(p)};
  if (student && !deployed_kind) return Error{"a student is for the deployed controller as teacher"};
  if (student && (student->obs_size() != policy.obs_size() || student->act_size() != policy.act_size() ||
                  student->info().ep_encoding != policy.info().ep_encoding ||
                  student->info().rate_scale != policy.info().rate_scale || student->info().u_max != policy.info().u_max))
    return Error{"the student's observation or action form differs from the teacher policy's"};
  const bool labels_only = deployed_kind ? student != nullptr : o.label_only;
  // The deployed controller (the prior) acts itself: its paired run would be the same episode.
  const bool prior_acts = deployed_kind ? student == nullptr : o.label_only;
  env::EnvOptions e = o.env;
  e.ep_encoding = policy.info().ep_encoding;
  e.rate_scale = policy.info().rate_scale;
  e.u_max = policy.info().u_max;
  if (policy.obs_size() != policy::observation_size(e.ep_encoding) || policy.act_size() != 1)
    return Error{"the policy's sizes (obs " + std::to_string(policy.obs_size()) + ", act " +
                 std::to_string(policy.act_size()) + ") do not fit the environment"};
  auto world = env::BatchEnv::create(e, 1);
  if (!world) return Error{world.message()};
  const int O = world->obs_size();
  if (out.size() == 0) {
    out.obs_size = O, out.act_size = 1, out.ep_encoding = e.ep_encoding, out.rate_scale = e.rate_scale, out.u_max = e.u_max;
    out.environment = trainer::environment_key(e);
    out.labels_only = labels_only;
  } else if (const std::string m = out.mismatch(e, O); !m.empty()) {
    return Error{"the demonstrations to append to differ from this policy's environment: " + m};
  } else if (out.labels_only != labels_only) {
    return Error{std::string("the demonstrations to append to are ") +
                 (out.labels_only ? "labels only (a student's or the deployed controller's states, labelled)"
                                  : "the teacher's own transitions (not labels only)")};
  }
  std::optional<control::LqrController> lqr;
  if (o.lqr_catch) {
    auto c = control::catch_lqr(e, o.catch_options);
    if (!c) return Error{c.message()};
    lqr.emplace(std::move(*c));
  }
  // The prior in the planner's rollouts: the policy, and the catch with one switch per sample.
  std::vector<control::CatchSwitch> switches(static_cast<std::size_t>(o.mppi.samples),
                                             control::CatchSwitch(o.catch_options));
  Prior prior = deployed_prior(policy, lqr ? &*lqr : nullptr, switches, e.u_max);
  std::optional<Mppi> planner;
  if (!deployed_kind) {
    auto m = Mppi::create(e, o.mppi, prior);
    if (!m) return Error{m.message()};
    planner.emplace(std::move(*m));
  }

  // The deployed controller's action for the one instance of `env` (the policy, then the catch);
  // `raw`, when given, receives the policy's own.
  auto deployed = [&](const env::BatchEnv& env, control::CatchSwitch& sw, float* raw = nullptr) {
    float a = 0;
    policy.act(env.observations(), 1, &a);
    if (raw) *raw = a;
    if (lqr) a = control::apply_catch(sw, *lqr, env.measured(0), env.target(0), e.u_max, a);
    return a;
  };

  // The prior alone on the episode `world` has just started (the paired comparison).
  auto alone = env::BatchEnv::create(e, 1);
  if (!alone) return Error{alone.message()};
  control::CatchSwitch alone_switch(o.catch_options);
  auto prior_return = [&] {
    if (prior_acts) return 0.0;  // the episode itself is the prior's (counted then)
    alone->reset_to(0, world->state(0), world->target(0));
    alone_switch.reset();
    env::StepOutput s;
    double ret = 0;
    for (int k = 0; k < e.episode_steps; ++k) {
      const float a = deployed(*alone, alone_switch);
      alone->step(&a, s);
      ret += s.reward[0];
      if (s.done(0)) break;
    }
    return ret;
  };

  control::CatchSwitch sw(o.catch_options);
  TeacherProgress p;
  double return_sum = 0, prior_sum = 0, prior_now = prior_return();
  std::vector<float> obs(static_cast<std::size_t>(O));
  env::StepOutput step;
  while (p.steps < o.steps && !stop.load()) {
    std::copy_n(world->observations(), O, obs.data());
    float raw = 0;
    const float base = deployed(*world, sw, &raw);
    const bool locked = lqr && sw.lqr_active();
    float label = base, a = base;  // kDeployed without a student: the deployed controller labels and acts
    if (planner) {
      if (o.fresh_plans) planner->reset();
      const float planned = static_cast<float>(planner->act(world->state(0), world->target(0), base, locked));
      label = locked ? raw : planned;
      a = o.label_only ? base : planned;
    } else if (student) {
      student->act(world->observations(), 1, &a);
    }
    world->step(&a, step);
    if (step.end[0] != env::EndReason::kNonFinite) {  // (counted by the environment; nothing to store)
      out.add(obs.data(), &a, step.reward[0], step.next_obs.data(), step.terminal(0), &label);
      ++p.steps;
    }
    if (step.done(0)) {
      ++p.episodes;
      return_sum += step.episode_return[0];
      p.mean_return = return_sum / static_cast<double>(p.episodes);
      prior_sum += prior_acts ? step.episode_return[0] : prior_now;
      p.prior_mean_return = prior_sum / static_cast<double>(p.episodes);
      prior_now = prior_return();  // of the episode the environment has just started
      if (planner) planner->reset();
      sw.reset();
      if (on_episode) on_episode(p);
    }
  }
  return p;
}

}  // namespace rdip::mpc
