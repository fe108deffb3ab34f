#include "trainer/learn_step.h"

namespace rdip::trainer {

Status learn_step(replay::ReplayStore& store, tqc::Agent& agent, Rng& rng, const replay::PriorityOptions& per,
                  LearnBuffers& buf, tqc::UpdateStats* stats) {
  const int B = agent.options().batch_size;
  replay::Batch& b = buf.batch;
  const bool prioritized = store.prioritized();
  if (!prioritized) {
    store.sample(rng, B, b);
  } else if (auto s = store.sample_prioritized(rng, B, per.beta(agent.updates()), b); !s) {
    return s;
  }
  const tqc::BatchView view{b.size, b.obs.data(), b.act.data(), b.reward.data(), b.next_obs.data(),
                            b.terminal.data(), prioritized ? b.weights.data() : nullptr};
  buf.td_errors.resize(prioritized ? static_cast<std::size_t>(B) : 0);
  if (auto s = agent.update(view, stats, prioritized ? buf.td_errors.data() : nullptr); !s) return s;
  if (prioritized) return store.update_priorities(b.ids.data(), buf.td_errors.data(), B).status();
  return Status::Ok();
}

}  // namespace rdip::trainer
