#include "control/batch_catch.h"

#include <algorithm>

namespace rdip::control {

Result<BatchCatch> BatchCatch::create(const env::EnvOptions& e, int n, const PolicyControllerOptions& o,
                                      const std::vector<int>& targets) {
  auto lqr = catch_lqr(e, o);
  if (!lqr) return Error{lqr.message()};
  std::array<bool, 4> catch_for{};
  for (int t : targets) {
    if (t < 0 || t > 3) return Error{"catch targets must be EPs 0..3, got " + std::to_string(t)};
    catch_for[static_cast<std::size_t>(t)] = true;
  }
  return BatchCatch(std::move(*lqr), std::vector<CatchSwitch>(static_cast<std::size_t>(n), CatchSwitch(o)), catch_for,
                    e.u_max);
}

void BatchCatch::apply(const env::BatchEnv& env, const float* actions, float* applied) {
  const int n = env.size();
  std::copy_n(actions, n * env::BatchEnv::kActionSize, applied);
  for (int i = 0; i < n; ++i)
    if (catch_for_[static_cast<std::size_t>(env.target(i))])
      applied[i] = apply_catch(switches_[static_cast<std::size_t>(i)], lqr_, env.measured(i), env.target(i), u_max_, applied[i]);
}

std::vector<std::uint8_t> BatchCatch::states() const {
  std::vector<std::uint8_t> on;
  for (const CatchSwitch& s : switches_) on.push_back(s.lqr_active() ? 1 : 0);
  return on;
}

Status BatchCatch::restore(const std::vector<std::uint8_t>& on) {
  if (on.size() != switches_.size())
    return Error{"catch switches for " + std::to_string(on.size()) + " instances, not " + std::to_string(switches_.size())};
  for (std::size_t i = 0; i < on.size(); ++i) switches_[i].set_lqr_active(on[i] != 0);
  return Status::Ok();
}

}  // namespace rdip::control
