// Does TQC learn? A task a correct TQC solves in a few thousand updates, where a broken sign, a
// wrong target or a dead actor gradient fails:
//
// Point mass to the origin. State (p, v); action a in [-1, 1]; v' = v + 0.2 a, p' = p + 0.2 v';
// reward -(p'^2 + 0.1 v'^2); 30-step episodes (truncated, never terminal); starts p ~ U(-1, 1),
// v ~ U(-0.5, 0.5). Doing nothing scores about -10 (30 E[p^2]); a random policy worse; a good
// controller about -2. Threshold: the deterministic policy's mean return over 50 fixed starts
// must beat -4 after 3000 updates.
#include <gtest/gtest.h>

#include <cmath>

#include "replay/replay_store.h"
#include "tqc/agent.h"

namespace rdip::tqc {
namespace {

struct PointMass {
  float p = 0, v = 0;
  int t = 0;
  static constexpr int kSteps = 30;
  void reset(Rng& r) {
    p = static_cast<float>(r.uniform(-1, 1));
    v = static_cast<float>(r.uniform(-0.5, 0.5));
    t = 0;
  }
  float step(float a) {
    a = std::fmax(-1.0f, std::fmin(1.0f, a));
    v += 0.2f * a;
    p += 0.2f * v;
    ++t;
    return -(p * p + 0.1f * v * v);
  }
  void obs(float* o) const { o[0] = p, o[1] = v; }
};

double evaluate(Agent& agent) {
  Rng starts(12345), unused(0);
  double total = 0;
  for (int e = 0; e < 50; ++e) {
    PointMass env;
    env.reset(starts);
    for (int k = 0; k < PointMass::kSteps; ++k) {
      float o[2], a;
      env.obs(o);
      agent.act(o, 1, &a, true, unused);
      total += env.step(a);
    }
  }
  return total / 50;
}

TEST(TqcLearning, PointMassToTheOriginWithinThreeThousandUpdates) {
  TqcOptions o;
  o.obs_size = 2;
  o.act_size = 1;
  o.actor_hidden = {64, 64};
  o.critic_hidden = {64, 64};
  o.batch_size = 128;
  o.actor_lr = o.critic_lr = o.alpha_lr = 1e-3f;
  o.gamma = 0.95f;
  o.seed = 3;
  auto created = Agent::create(o);
  ASSERT_TRUE(created.ok()) << created.message();
  Agent agent = std::move(created).value();
  auto store = replay::ReplayStore::create({2, 1}, 100000);
  ASSERT_TRUE(store.ok());

  const double before = evaluate(agent);
  Rng rng(7);
  PointMass env;
  env.reset(rng);
  replay::Batch batch;
  const int learning_starts = 500, updates = 3000;
  for (int step = 0; step < learning_starts + updates; ++step) {
    float o0[2], o1[2], a;
    env.obs(o0);
    if (step < learning_starts) a = static_cast<float>(rng.uniform(-1, 1));
    else agent.act(o0, 1, &a, false, rng);
    const float r = env.step(a);
    env.obs(o1);
    ASSERT_TRUE(store->add(o0, &a, r, o1, false).ok());
    if (env.t == PointMass::kSteps) env.reset(rng);
    if (step >= learning_starts) {
      store->sample(rng, o.batch_size, batch);
      ASSERT_TRUE(agent.update({batch.size, batch.obs.data(), batch.act.data(), batch.reward.data(),
                                batch.next_obs.data(), batch.terminal.data()}).ok());
    }
  }
  const double after = evaluate(agent);
  RecordProperty("return_before", std::to_string(before));
  RecordProperty("return_after", std::to_string(after));
  std::printf("point mass: mean return %.3f before, %.3f after %d updates\n", before, after, updates);
  EXPECT_GT(after, -4.0);
}

}  // namespace
}  // namespace rdip::tqc
