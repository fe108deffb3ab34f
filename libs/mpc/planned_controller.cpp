#include "mpc/planned_controller.h"

#include <vector>

namespace rdip::mpc {

struct PlannedController::Impl {
  Impl(const policy::Policy& p, const control::LqrController* l, const control::PolicyControllerOptions& c, int samples)
      : policy(p), switches(static_cast<std::size_t>(samples), control::CatchSwitch(c)) {
    if (l) lqr.emplace(*l);
  }
  policy::Policy policy;  // the prior in the rollouts (its own copy: act() keeps a workspace)
  std::optional<control::LqrController> lqr;
  std::vector<control::CatchSwitch> switches;  // the catch's, one per sample
  double u_max = 1;
  std::optional<Mppi> planner;
};

Prior deployed_prior(policy::Policy& policy, const control::LqrController* lqr,
                     std::vector<control::CatchSwitch>& switches, double u_max) {
  return [&policy, lqr, &switches, u_max](const env::BatchEnv& rollouts, bool restart, float* a, char* locked) {
    policy.act(rollouts.observations(), rollouts.size(), a);
    for (int i = 0; i < rollouts.size(); ++i) {
      locked[i] = 0;
      if (!lqr) continue;
      auto& sw = switches[static_cast<std::size_t>(i)];
      if (restart) sw.reset();
      a[i] = control::apply_catch(sw, *lqr, rollouts.measured(i), rollouts.target(i), u_max, a[i]);
      locked[i] = sw.lqr_active() ? 1 : 0;
    }
  };
}

PlannedController::PlannedController(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
PlannedController::PlannedController(PlannedController&&) noexcept = default;
PlannedController& PlannedController::operator=(PlannedController&&) noexcept = default;
PlannedController::~PlannedController() = default;

Result<PlannedController> PlannedController::create(const policy::Policy& policy, const env::EnvOptions& env,
                                                    const MppiOptions& mppi, const control::LqrController* lqr,
                                                    const control::PolicyControllerOptions& catch_options) {
  if (auto p = mppi.validate(); !p.empty()) return Error{"planner: " + join_problems(p)};
  env::EnvOptions e = env;
  e.encoders = {};      // the rollouts are the controller's model: exact states in them
  e.param_spread = 0;   // and the nominal parameters
  e.ep_encoding = policy.info().ep_encoding;
  e.rate_scale = policy.info().rate_scale;
  e.u_max = policy.info().u_max;
  if (policy.obs_size() != policy::observation_size(e.ep_encoding) || policy.act_size() != 1)
    return Error{"planner: the policy's sizes (obs " + std::to_string(policy.obs_size()) + ", act " +
                 std::to_string(policy.act_size()) + ") do not fit its encoding"};
  auto impl = std::make_unique<Impl>(policy, lqr, catch_options, mppi.samples);
  impl->u_max = e.u_max;
  // (The Impl never moves: the prior's references into it stay valid.)
  Prior prior = deployed_prior(impl->policy, impl->lqr ? &*impl->lqr : nullptr, impl->switches, e.u_max);
  auto m = Mppi::create(e, mppi, std::move(prior));
  if (!m) return Error{"planner: " + m.message()};
  impl->planner.emplace(std::move(*m));
  return PlannedController(std::move(impl));
}

double PlannedController::u_max() const { return impl_->u_max; }

double PlannedController::act(const model::State& x, model::Equilibrium target, double base, bool locked,
                              std::uint64_t seed, double held) {
  Mppi& m = *impl_->planner;
  m.reset();
  m.reseed(seed);
  return m.act(x, target, base, locked, held);
}

}  // namespace rdip::mpc
