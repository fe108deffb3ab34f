#include "trainer/learn_step.h"

#include <algorithm>
#include <utility>

namespace rdip::trainer {

Status learn_step(replay::ReplayStore& store, tqc::Agent& agent, Rng& rng, const replay::PriorityOptions& per,
                  LearnBuffers& buf, tqc::UpdateStats* stats, const DemoMix& demos) {
  const int B = agent.options().batch_size;
  replay::Batch& b = buf.batch;
  const bool prioritized = store.prioritized();
  // Columns [0, B - D) from the agent's replay, [B - D, B) from the demonstrations.
  const int D = demos.store && demos.per_batch > 0 && !prioritized ? std::min(demos.per_batch, B - 1) : 0;
  if (D > 0) {
    store.sample(rng, B - D, b);
    demos.store->sample(rng, D, buf.demo_batch);
    const replay::Batch& d = buf.demo_batch;
    for (auto [to, from] : {std::pair{&b.obs, &d.obs}, {&b.act, &d.act}, {&b.reward, &d.reward},
                            {&b.next_obs, &d.next_obs}, {&b.terminal, &d.terminal}})
      to->insert(to->end(), from->begin(), from->end());  // no allocation after the first step
    b.size = B;
  } else if (!prioritized) {
    store.sample(rng, B, b);
  } else if (auto s = store.sample_prioritized(rng, B, per.beta(agent.updates()), b); !s) {
    return s;
  }
  tqc::BatchView view{b.size, b.obs.data(), b.act.data(), b.reward.data(), b.next_obs.data(),
                      b.terminal.data(), prioritized ? b.weights.data() : nullptr};
  if (D > 0) view.demo_from = B - D;
  buf.td_errors.resize(prioritized ? static_cast<std::size_t>(B) : 0);
  if (auto s = agent.update(view, stats, prioritized ? buf.td_errors.data() : nullptr); !s) return s;
  if (prioritized) return store.update_priorities(b.ids.data(), buf.td_errors.data(), B).status();
  return Status::Ok();
}

}  // namespace rdip::trainer
