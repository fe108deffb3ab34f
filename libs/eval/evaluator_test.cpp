#include "eval/evaluator.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>

#include "tqc/agent.h"
#include "tqc/export.h"

namespace rdip::eval {
namespace {

// A policy that always outputs 0: the pendulums swing freely.
policy::Policy zero_policy() { return policy::Policy::zero(10, 1); }

TEST(Evaluator, DoingNothingHoldsDownDownOnly) {
  policy::Policy policy = zero_policy();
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
      if (i != 0 || j != 0) {
        EXPECT_EQ(r->matrix[i][j].successes, 0) << i << "->" << j;
      }
  EXPECT_EQ(r->worst_transition_rate(), 0.0);
  // One settle time per success, inside [0, horizon - hold]; none where no trial succeeded.
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      const Cell& c = r->matrix[i][j];
      ASSERT_EQ(c.settle_s.size(), static_cast<std::size_t>(c.successes)) << i << "->" << j;
      for (double t : c.settle_s) {
        EXPECT_GE(t, 0.0);
        EXPECT_LE(t, o.horizon_s - o.hold_s + 1e-9);
      }
      if (c.successes == 0) {
        EXPECT_TRUE(std::isnan(c.settle_median_s()) && std::isnan(c.settle_max_s()));
      }
    }
  EXPECT_LE(r->matrix[0][0].settle_median_s(), r->matrix[0][0].settle_max_s());
  EXPECT_GE(r->matrix[0][0].settle_median_s(), 0.0);
  EXPECT_GT(r->mean_reward, 0.0);
  EXPECT_LT(r->mean_reward, 897.0);
  // An impulse at EP0 leaves an undamped swing much larger than the tolerance: no recovery.
  EXPECT_EQ(r->recovery[0][0].successes, 0);
  EXPECT_EQ(r->recovery[3][1].successes, 0);
  const std::string json = to_json(*r, o, "zero.rdpol");
  const auto j = nlohmann::json::parse(json);
  EXPECT_EQ(j["worst_transition"], 0.0) << json;
  ASSERT_EQ(j["settle_median_s"].size(), 4u) << json;
  EXPECT_TRUE(j["settle_median_s"][0][1].is_null()) << json;  // the cells no trial passed
  EXPECT_NEAR(j["settle_median_s"][0][0].get<double>(), r->matrix[0][0].settle_median_s(), 5e-4) << json;  // to 3 decimals
}

// The deployed controller: with the LQR catching near the target, the do-nothing policy holds
// every equilibrium (each start is inside the catch region) and still reaches no other one;
// under the rig's encoders too (the catch is fed the measured state).
TEST(Evaluator, LqrCatchHoldsEveryEquilibriumWithADoNothingPolicy) {
  policy::Policy policy = zero_policy();
  EvalOptions o;
  o.trials = 3;
  o.reward_episodes = 4;
  o.lqr_catch = true;
  for (bool encoders : {false, true}) {
    if (encoders) o.env.encoders = env::rig_encoders();
    auto r = evaluate(policy, o);
    ASSERT_TRUE(r.ok()) << r.message();
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j)
        EXPECT_EQ(r->matrix[i][j].successes, i == j ? 3 : 0) << i << "->" << j << " encoders " << encoders;
    // Each start is inside the catch region: the holds settle within the first second.
    for (int i = 0; i < 4; ++i) EXPECT_LT(r->matrix[i][i].settle_max_s(), 1.0) << "EP" << i << " encoders " << encoders;
    EXPECT_NE(to_json(*r, o, "zero.rdpol").find("\"controller\": \"policy + LQR catch\""), std::string::npos);
  }
}

TEST(Evaluator, SettleTimesSummariseAsMedianAndSlowest) {
  Cell c;
  EXPECT_TRUE(std::isnan(c.settle_median_s()));
  c.settle_s = {3.0, 1.0, 2.0};
  EXPECT_DOUBLE_EQ(c.settle_median_s(), 2.0);
  EXPECT_DOUBLE_EQ(c.settle_max_s(), 3.0);
  c.settle_s.push_back(4.0);
  EXPECT_DOUBLE_EQ(c.settle_median_s(), 2.5);
  EXPECT_DOUBLE_EQ(c.settle_max_s(), 4.0);
}

// The breakdown adds up: its per-second means sum to the mean reward (x steps per second), its
// per-target returns average to it, and a do-nothing policy aimed at EP0 ends with the
// pendulums' angle factors far from 1 (an undamped swing from a random start).
TEST(Evaluator, RewardBreakdownAddsUpToTheMeanReward) {
  policy::Policy policy = zero_policy();
  EvalOptions o;
  o.trials = 1;
  o.reward_episodes = 24;
  auto r = evaluate(policy, o);
  ASSERT_TRUE(r.ok()) << r.message();
  const RewardBreakdown& b = r->reward_breakdown;
  ASSERT_EQ(b.per_second.size(), 10u);  // 1000 steps of 10 ms
  double per_second_sum = 0;
  for (double v : b.per_second) per_second_sum += 100 * v;
  EXPECT_NEAR(per_second_sum, r->mean_reward, 1e-6 * r->mean_reward);
  double by_target = 0;
  int episodes = 0;
  for (int t = 0; t < 4; ++t) by_target += b.return_by_target[t] * b.episodes_by_target[t], episodes += b.episodes_by_target[t];
  EXPECT_EQ(episodes, 24);
  EXPECT_NEAR(by_target / episodes, r->mean_reward, 1e-6 * r->mean_reward);
  EXPECT_EQ(b.final_factors[0], 1.0);  // u = 0 throughout
  for (double f : b.final_factors) {
    EXPECT_GT(f, 0.0);
    EXPECT_LE(f, 1.0);
  }
  EXPECT_LT(b.final_factors[2], 0.9);  // alpha: swinging, not at any one target
  // The factors by second cover the same steps: seconds 9 and 10 are the last 2 s (the 10th
  // has 99 steps with factors: the last one truncates the episode, which moves to a new start).
  ASSERT_EQ(b.per_second_factors.size(), 10u);
  for (int j = 0; j < 7; ++j)
    EXPECT_NEAR((100 * b.per_second_factors[8][j] + 99 * b.per_second_factors[9][j]) / 199, b.final_factors[j], 1e-9) << j;
  for (const auto& f : b.per_second_factors) EXPECT_EQ(f[0], 1.0);  // u = 0
  EXPECT_LT(b.per_second_factors[0][6], b.per_second_factors[9][6]);  // beta' from Eq. (15)'s 20 rad/s
  EXPECT_GT(b.final_reward, 0.0);
  EXPECT_EQ(b.terminated, 0);
  const auto j = nlohmann::json::parse(to_json(*r, o, "zero.rdpol"));
  EXPECT_EQ(j["reward_breakdown"]["terminated_episodes"], 0) << j;
  EXPECT_EQ(j["reward_breakdown"]["per_second_factors"]["names"][0], "u") << j;
  EXPECT_EQ(j["reward_breakdown"]["per_second_factors"]["means"].size(), 10u) << j;
}

// Another seed draws other reward episodes, not the same ones shifted by one: with a do-nothing
// policy (deterministic), seed 1's single episode is not seed 0's second.
TEST(Evaluator, SeedsDrawDisjointRewardEpisodes) {
  policy::Policy policy = zero_policy();
  EvalOptions o;
  o.trials = 1;
  auto mean = [&](std::uint64_t seed, int episodes) {
    o.seed = seed, o.reward_episodes = episodes;
    auto r = evaluate(policy, o);
    EXPECT_TRUE(r.ok()) << r.message();
    return r->mean_reward;
  };
  const double first = mean(0, 1), second = 2 * mean(0, 2) - first;
  EXPECT_GT(std::abs(mean(1, 1) - second), 1e-6 * std::abs(second));
  EXPECT_EQ(mean(1, 1), mean(1, 1));  // and one seed is one draw
}

// mean_return is evaluate()'s reward part on the episodes of the seed it is given (seed S's are
// those of env seed 1000003 (S + 1)), with or without the catch; another seed, other episodes;
// bad options are refused.
TEST(Evaluator, MeanReturnIsTheRewardPartOnTheGivenEpisodes) {
  policy::Policy policy = zero_policy();
  for (bool catcher : {false, true}) {
    EvalOptions o;
    o.trials = 1, o.reward_episodes = 6, o.seed = 4, o.lqr_catch = catcher;
    auto full = evaluate(policy, o);
    ASSERT_TRUE(full.ok()) << full.message();
    auto alone = mean_return(policy, o, 1000003ULL * 5);
    ASSERT_TRUE(alone.ok()) << alone.message();
    EXPECT_DOUBLE_EQ(*alone, full->mean_reward);
    auto other = mean_return(policy, o, 1000003ULL * 5 + 6);
    ASSERT_TRUE(other.ok());
    EXPECT_NE(*other, *alone);
  }
  EvalOptions bad;
  bad.reward_episodes = 0;
  auto r = mean_return(policy, bad, 1);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("reward_episodes must be in [1, 100000], got 0"), std::string::npos) << r.message();
}

TEST(Evaluator, RejectsAPolicyOfTheWrongShape) {
  tqc::TqcOptions o;
  o.obs_size = 7;
  o.actor_hidden = {8};
  o.critic_hidden = {8};
  o.batch_size = 4;
  auto agent = std::move(tqc::Agent::create(o)).value();
  policy::Policy p = tqc::export_policy(agent, {});
  auto r = evaluate(p, {});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("takes 7 observations"), std::string::npos) << r.message();
}

// Issue 7's robustness list, in its order, with the rig's encoders and latency in 1 ms steps.
TEST(Evaluator, RobustnessConditionsAreIssue7s) {
  env::EnvOptions e;
  const auto c = robustness_conditions(e);
  ASSERT_EQ(c.size(), 6u);
  const char* names[6] = {"nominal", "params10", "encoders", "latency1ms", "latency2ms", "combined"};
  for (int k = 0; k < 6; ++k) EXPECT_EQ(c[k].name, names[k]);
  EXPECT_FALSE(c[0].encoders.on());
  EXPECT_EQ(c[0].latency_steps, 0);
  EXPECT_EQ(c[0].param_spread, 0.0);
  EXPECT_EQ(c[1].param_spread, 0.1);
  EXPECT_EQ(c[2].encoders.counts_theta, 20000);
  EXPECT_EQ(c[2].encoders.counts_alpha, 8192);
  EXPECT_EQ(c[2].encoders.counts_beta, 4096);
  EXPECT_EQ(c[3].latency_steps, 1);
  EXPECT_EQ(c[4].latency_steps, 2);
  EXPECT_EQ(c[5].param_spread, 0.1);
  EXPECT_EQ(c[5].latency_steps, 2);
  EXPECT_EQ(c[5].encoders.counts_beta, 4096);
  e.dt = 5e-4;  // latency is in physics steps
  EXPECT_EQ(robustness_conditions(e)[4].latency_steps, 4);
}

// The nominal condition is evaluate()'s matrix and recovery (same seed, same starts: the
// skipped mean reward does not shift them); every condition is in the report.
TEST(Evaluator, RobustnessRunsTheMatrixAndRecoveryPerCondition) {
  policy::Policy policy = zero_policy();
  EvalOptions o;
  o.trials = 2;
  o.reward_episodes = 2;
  o.seed = 3;
  auto base = evaluate(policy, o);
  ASSERT_TRUE(base.ok()) << base.message();
  const auto conditions = robustness_conditions(o.env);
  auto r = evaluate_robustness(policy, o, conditions);
  ASSERT_TRUE(r.ok()) << r.message();
  ASSERT_EQ(r->size(), conditions.size());
  const EvalReport& nominal = (*r)[0].report;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) EXPECT_EQ(nominal.matrix[i][j].successes, base->matrix[i][j].successes);
    for (int k = 0; k < 2; ++k) EXPECT_EQ(nominal.recovery[i][k].trials, 2);
  }
  EXPECT_EQ(nominal.reward_episodes, 0);
  for (const auto& c : *r) {
    EXPECT_EQ(c.report.matrix[0][0].trials, 2) << c.condition.name;
    EXPECT_EQ(c.report.matrix[0][0].successes, 2) << c.condition.name;  // EP0 holds itself
  }
  const auto j = nlohmann::json::parse(to_json(*base, o, "zero.rdpol", *r));
  const auto& written = j["robustness"]["conditions"];
  ASSERT_EQ(written.size(), conditions.size()) << j;
  for (std::size_t k = 0; k < conditions.size(); ++k) EXPECT_EQ(written[k]["name"], conditions[k].name) << j;
  const auto& combined = written.back();
  EXPECT_EQ(combined["encoder_counts"], nlohmann::json({20000, 8192, 4096})) << j;
  EXPECT_EQ(combined["rate_window"], 10) << j;
  EXPECT_EQ(combined["latency_ms"], 2.0) << j;
  EXPECT_EQ(combined["param_spread"], 0.1) << j;
  EXPECT_EQ(to_json(*base, o, "zero.rdpol").find("\"robustness\""), std::string::npos);
}

// Each of a condition's settings reaches the environment: an invalid one is refused, naming the
// condition and the field.
TEST(Evaluator, RobustnessConditionsReachTheEnvironment) {
  policy::Policy policy = zero_policy();
  EvalOptions o;
  o.trials = 1;
  Condition late{"late", "late", {}, 10, 0.0}, spread{"wide", "wide", {}, 0, 1.5}, enc{"enc", "enc", {}, 0, 0.0};
  enc.encoders.counts_alpha = -4;
  for (const auto& [c, text] : {std::pair{late, "latency_steps"}, {spread, "param_spread"}, {enc, "encoders.counts_alpha"}}) {
    auto r = evaluate_robustness(policy, o, {c});
    ASSERT_FALSE(r.ok()) << c.name;
    EXPECT_EQ(r.message().rfind(c.name + ": ", 0), 0u) << r.message();
    EXPECT_NE(r.message().find(text), std::string::npos) << r.message();
  }
}

}  // namespace
}  // namespace rdip::eval

namespace rdip::eval {
namespace {

// The paper's statistic on hand-made returns: blocks of 10 in turn, the rest left out.
// Planning at run time: the do-nothing policy refined by fresh plans damps its swings toward
// EP0 (a higher mean reward than the policy alone), and the report does not depend on how many
// threads plan (each plan is seeded by the seed, the instance and the step).
TEST(Evaluator, PlanningAtRunTimeBeatsItsPriorOnAnyNumberOfThreads) {
  policy::Policy policy = zero_policy();
  EvalOptions o;
  o.trials = 1, o.reward_episodes = 4, o.seed = 3;
  o.horizon_s = 1.5, o.hold_s = 0.5, o.settle_s = 0.2, o.recover_s = 0.5;
  o.env.episode_steps = 150;
  o.env.fixed_target = 0;
  auto alone = evaluate(policy, o);
  ASSERT_TRUE(alone.ok()) << alone.message();
  mpc::MppiOptions m;
  m.samples = 16, m.horizon = 20, m.sigma = 0.5;
  o.plan = m;
  auto one = evaluate(policy, o);
  ASSERT_TRUE(one.ok()) << one.message();
  o.plan_threads = 3;
  auto three = evaluate(policy, o);
  ASSERT_TRUE(three.ok()) << three.message();
  EXPECT_GT(one->mean_reward, alone->mean_reward + 2.0) << alone->mean_reward;
  EXPECT_EQ(one->mean_reward, three->mean_reward);
  EXPECT_EQ(one->reward_breakdown.episode_returns, three->reward_breakdown.episode_returns);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) EXPECT_EQ(one->matrix[i][j].settle_s, three->matrix[i][j].settle_s) << i << j;
  EXPECT_NE(to_json(*one, o, "zero.rdpol").find("\"planning\": {\"samples\": 16"), std::string::npos);
  o.plan->samples = 1;
  auto bad = evaluate(policy, o);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("plan: samples"), std::string::npos) << bad.message();
}

TEST(Evaluator, BlockMeansAreThePapersTenEpisodeAverages) {
  std::vector<double> r(25, 850.0);
  for (int i = 10; i < 20; ++i) r[i] = 900.0;  // the second block reaches 897
  r[24] = 1000.0;                              // in the incomplete third block: left out
  auto m = block_means(r, 10, 897.0);
  ASSERT_TRUE(m.ok()) << m.message();
  EXPECT_EQ(m->blocks, 2);
  EXPECT_DOUBLE_EQ(m->max_mean, 900.0);
  EXPECT_DOUBLE_EQ(m->share_at_least, 0.5);
  EXPECT_GT(m->episode_std, 20.0);
  r[19] = 870.0;  // one episode less and the block falls short: 897.0
  m = block_means(r, 10, 897.0);
  EXPECT_DOUBLE_EQ(m->share_at_least, 0.5);
  r[18] = 869.0;
  m = block_means(r, 10, 897.0);
  EXPECT_DOUBLE_EQ(m->share_at_least, 0.0);
  EXPECT_FALSE(block_means(r, 0, 897.0).ok());
  auto few = block_means({1.0, 2.0}, 10, 897.0);
  ASSERT_FALSE(few.ok());
  EXPECT_NE(few.message().find("fewer than one block of 10"), std::string::npos) << few.message();
}

// The impulse's spread: the deployed do-nothing controller (the LQR alone) recovers EP3 from
// an alpha' impulse up to ~1.2 rad/s and from none of 1.45; spread by +-30 % over its trials,
// some of the 1.45 impulses fall below the edge and some above.
TEST(Evaluator, ImpulseSpreadDrawsEachTrialsImpulseAroundTheStatedOne) {
  policy::Policy policy = zero_policy();
  EvalOptions o;
  o.trials = 20;
  o.reward_episodes = 1;
  o.lqr_catch = true;
  o.impulse_dalpha = 1.45;
  auto fixed = evaluate(policy, o);
  ASSERT_TRUE(fixed.ok()) << fixed.message();
  EXPECT_EQ(fixed->recovery[3][0].successes, 0);
  o.impulse_spread = 0.3;
  auto spread = evaluate(policy, o);
  ASSERT_TRUE(spread.ok()) << spread.message();
  EXPECT_GT(spread->recovery[3][0].successes, 0);
  EXPECT_LT(spread->recovery[3][0].successes, 20);
  // The matrix is drawn before the impulses: the spread leaves it as it was.
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) EXPECT_EQ(spread->matrix[i][j].successes, fixed->matrix[i][j].successes);
  EXPECT_NE(to_json(*spread, o, "zero.rdpol").find("\"impulse_spread\": 0.3"), std::string::npos);
  for (double bad : {-0.1, 1.5}) {
    o.impulse_spread = bad;
    auto r = evaluate(policy, o);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.message().find("impulse_spread"), std::string::npos) << r.message();
  }
}

}  // namespace
}  // namespace rdip::eval
