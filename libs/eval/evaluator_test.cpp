#include "eval/evaluator.h"

#include <gtest/gtest.h>

#include "tqc/agent.h"

namespace rdip::eval {
namespace {

// A policy that always outputs 0: the pendulums swing freely.
tqc::Policy zero_policy() { return tqc::Policy::zero(10, 1); }

TEST(Evaluator, DoingNothingHoldsDownDownOnly) {
  tqc::Policy policy = zero_policy();
  EvalOptions o;
  o.trials = 4;
  o.reward_episodes = 8;
  o.start_angle_noise = 0.02;
  o.start_rate_noise = 0.02;
  auto r = evaluate(policy, o);
  ASSERT_TRUE(r.ok()) << r.message();
  EXPECT_EQ(r->matrix[0][0].trials, 4);
  EXPECT_EQ(r->matrix[0][0].successes, 4);  // EP0 is stable: a small swing stays within tolerance
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      if (i != 0 || j != 0) EXPECT_EQ(r->matrix[i][j].successes, 0) << i << "->" << j;
  EXPECT_EQ(r->worst_transition_rate(), 0.0);
  EXPECT_GT(r->mean_reward, 0.0);
  EXPECT_LT(r->mean_reward, 897.0);
  // An impulse at EP0 leaves an undamped swing much larger than the tolerance: no recovery.
  EXPECT_EQ(r->recovery[0][0].successes, 0);
  EXPECT_EQ(r->recovery[3][1].successes, 0);
  const std::string json = r->to_json(o, "zero.rdpol");
  EXPECT_NE(json.find("\"worst_transition\": 0.0000"), std::string::npos) << json;
}

TEST(Evaluator, RejectsAPolicyOfTheWrongShape) {
  tqc::TqcOptions o;
  o.obs_size = 7;
  o.actor_hidden = {8};
  o.critic_hidden = {8};
  o.batch_size = 4;
  auto agent = std::move(tqc::Agent::create(o)).value();
  tqc::Policy p = tqc::Policy::from_agent(agent, {});
  auto r = evaluate(p, {});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("takes 7 observations"), std::string::npos) << r.message();
}

}  // namespace
}  // namespace rdip::eval
