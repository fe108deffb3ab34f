// One learning step of `rdip train --local`: a minibatch from the replay store, one TQC update,
// and with prioritized replay (Schaul et al. 2016) the importance weights in and the samples' TD
// errors back as their new priorities; with demonstrations, part of each minibatch comes from
// them (trainer/demos.h). Shared by LocalTrainer and its benchmark.
#pragma once

#include <vector>

#include "core/result.h"
#include "core/rng.h"
#include "replay/replay_store.h"
#include "tqc/agent.h"

namespace rdip::trainer {

// Buffers reused between steps (no allocation once they hold a batch).
struct LearnBuffers {
  replay::Batch batch, demo_batch;
  std::vector<float> td_errors;
};

// Demonstrations mixed into each minibatch: `per_batch` of its transitions drawn uniformly from
// `store` (uniform replay only), the rest from the agent's own; the agent sees which columns
// they are (BatchView::demo_from: behaviour cloning when its bc_weight > 0).
struct DemoMix {
  const replay::ReplayStore* store = nullptr;
  int per_batch = 0;
};

// Samples with `rng` (uniform, or prioritized when the store is, beta from the agent's update
// count and `per`), updates `agent`, and sets the priorities. Errors: those of the agent's update
// (the store is unchanged then).
Status learn_step(replay::ReplayStore& store, tqc::Agent& agent, Rng& rng, const replay::PriorityOptions& per,
                  LearnBuffers& buffers, tqc::UpdateStats* stats, const DemoMix& demos = {});

}  // namespace rdip::trainer
