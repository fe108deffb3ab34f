#include "tqc/agent.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace rdip::tqc {
namespace {

TqcOptions small_options() {
  TqcOptions o;
  o.obs_size = 5;
  o.act_size = 2;
  o.actor_hidden = {32, 32};
  o.critic_hidden = {32, 32};
  o.n_critics = 3;
  o.n_quantiles = 7;
  o.quantiles_to_drop = 2;
  o.batch_size = 16;
  o.seed = 11;
  return o;
}

// A deterministic stream of synthetic batches: batch k is the same for every caller.
struct BatchMaker {
  explicit BatchMaker(const TqcOptions& options) : o(options) {}
  TqcOptions o;
  std::vector<float> obs, act, reward, next_obs, terminal;
  BatchView make(int k) {
    Rng r(1000 + static_cast<std::uint64_t>(k));
    const int B = o.batch_size;
    obs.resize(o.obs_size * B), next_obs.resize(o.obs_size * B);
    act.resize(o.act_size * B), reward.resize(B), terminal.resize(B);
    for (auto& v : obs) v = static_cast<float>(r.uniform(-1, 1));
    for (auto& v : next_obs) v = static_cast<float>(r.uniform(-1, 1));
    for (auto& v : act) v = static_cast<float>(r.uniform(-1, 1));
    for (auto& v : reward) v = static_cast<float>(r.uniform(0, 1));
    for (auto& v : terminal) v = r.uniform() < 0.1 ? 1.0f : 0.0f;
    return {B, obs.data(), act.data(), reward.data(), next_obs.data(), terminal.data()};
  }
};

Agent make(const TqcOptions& o) {
  auto a = Agent::create(o);
  EXPECT_TRUE(a.ok()) << (a.ok() ? "" : a.message());
  return std::move(a).value();
}

TEST(TqcOptions, DefaultsAreSb3ContribsAndValidationNamesFields) {
  TqcOptions o;
  o.obs_size = 10;
  EXPECT_TRUE(o.validate().empty());
  EXPECT_EQ(o.n_critics, 2);
  EXPECT_EQ(o.n_quantiles, 25);
  EXPECT_EQ(o.quantiles_to_drop, 2);
  EXPECT_EQ(o.batch_size, 256);
  EXPECT_EQ(o.target_atoms(), 46);
  EXPECT_EQ(o.resolved_target_entropy(), -1.0f);
  o.gamma = 1.0f;
  o.quantiles_to_drop = 25;
  o.critic_hidden = {};
  auto a = Agent::create(o);
  ASSERT_FALSE(a.ok());
  for (const char* s : {"gamma must be in (0, 1)", "quantiles_to_drop", "critic_hidden"})
    EXPECT_NE(a.message().find(s), std::string::npos) << a.message();
}

TEST(Agent, UpdateRunsAndReportsFiniteStatistics) {
  TqcOptions o = small_options();
  Agent agent = make(o);
  BatchMaker bm(o);
  UpdateStats st;
  for (int k = 0; k < 20; ++k) ASSERT_TRUE(agent.update(bm.make(k), &st).ok());
  EXPECT_EQ(agent.updates(), 20);
  for (float v : {st.critic_loss, st.actor_loss, st.alpha, st.alpha_loss, st.q_mean, st.entropy})
    EXPECT_TRUE(std::isfinite(v));
  EXPECT_GT(st.critic_loss, 0.0f);
  EXPECT_LT(agent.alpha(), 1.0f);  // entropy above -dim(A) early on: alpha decreases
  BatchView wrong = bm.make(0);
  wrong.size = 8;
  EXPECT_FALSE(agent.update(wrong).ok());
}

TEST(Agent, ActIsTanhOfTheMeanOrASampleInRange) {
  TqcOptions o = small_options();
  Agent agent = make(o);
  std::vector<float> obs(o.obs_size * 3, 0.3f), det(o.act_size * 3), sto(o.act_size * 3);
  Rng rng(1);
  agent.act(obs.data(), 3, det.data(), true, rng);
  agent.act(obs.data(), 3, sto.data(), false, rng);
  const auto head = agent.actor().forward(nn::ConstMatrixMap<float>(obs.data(), o.obs_size, 3));
  for (int j = 0; j < 3; ++j)
    for (int i = 0; i < o.act_size; ++i) {
      EXPECT_FLOAT_EQ(det[j * o.act_size + i], std::tanh(head(i, j)));
      EXPECT_LE(std::abs(sto[j * o.act_size + i]), 1.0f);
      EXPECT_NE(sto[j * o.act_size + i], det[j * o.act_size + i]);
    }
}

std::vector<float> all_params(Agent& a, const TqcOptions& o) {
  std::vector<float> p(a.actor().params().data(), a.actor().params().data() + a.actor().num_params());
  for (int n = 0; n < o.n_critics; ++n) {
    auto c = a.critic(n).params(), t = a.target(n).params();
    p.insert(p.end(), c.data(), c.data() + c.size());
    p.insert(p.end(), t.data(), t.data() + t.size());
  }
  p.push_back(a.log_alpha());
  return p;
}

// N updates equal N/2, save, load into a fresh agent, N/2: bit for bit.
TEST(Agent, ResumeFromCheckpointIsBitIdentical) {
  const TqcOptions o = small_options();
  BatchMaker bm(o);
  const int n = 40;
  Agent straight = make(o);
  for (int k = 0; k < n; ++k) ASSERT_TRUE(straight.update(bm.make(k)).ok());

  Agent first = make(o);
  for (int k = 0; k < n / 2; ++k) ASSERT_TRUE(first.update(bm.make(k)).ok());
  const std::string path = testing::TempDir() + "tqc_resume.ckpt";
  ASSERT_TRUE(first.save_checkpoint(path).ok());
  TqcOptions other_seed = o;
  other_seed.seed = 999;  // the checkpoint carries the generator: the seed must not matter
  Agent resumed = make(other_seed);
  const Status s = resumed.load_checkpoint(path);
  ASSERT_TRUE(s.ok()) << s.message();
  EXPECT_EQ(resumed.updates(), n / 2);
  for (int k = n / 2; k < n; ++k) ASSERT_TRUE(resumed.update(bm.make(k)).ok());

  const auto a = all_params(straight, o), b = all_params(resumed, o);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a[i], b[i]) << "parameter " << i;
  // And the comparison can fail: one more update on one side breaks equality.
  ASSERT_TRUE(resumed.update(bm.make(n)).ok());
  EXPECT_NE(all_params(resumed, o), a);
}

// The critics on 1, 2 or 3 threads: the same bits (the sums over critics are taken in critic
// order after the threads join), with prioritized weights and TD errors too; a checkpoint load
// keeps the agent's threads.
TEST(Agent, UpdatesGiveTheSameBitsOnAnyNumberOfThreads) {
  const TqcOptions o = small_options();
  BatchMaker bm(o);
  std::vector<float> weight(o.batch_size), td1(o.batch_size), td(o.batch_size);
  for (int j = 0; j < o.batch_size; ++j) weight[static_cast<std::size_t>(j)] = 0.25f + 0.05f * static_cast<float>(j);
  auto run = [&](int threads, std::vector<float>* td_out) {
    Agent a = make(o);
    a.set_threads(threads);
    EXPECT_EQ(a.threads(), threads);
    for (int k = 0; k < 30; ++k) {
      BatchView b = bm.make(k);
      if (k % 2 == 1) b.weight = weight.data();
      EXPECT_TRUE(a.update(b, nullptr, k % 2 == 1 ? td_out->data() : nullptr).ok());
    }
    return all_params(a, o);
  };
  const auto one = run(1, &td1);
  for (int threads : {2, 3}) {
    const auto many = run(threads, &td);
    ASSERT_EQ(one.size(), many.size());
    for (std::size_t i = 0; i < one.size(); ++i) ASSERT_EQ(one[i], many[i]) << threads << " threads, parameter " << i;
    EXPECT_EQ(td1, td) << threads << " threads: the TD errors";
  }
  Agent a = make(o);
  a.set_threads(2);
  const std::string path = testing::TempDir() + "tqc_threads.ckpt";
  ASSERT_TRUE(a.save_checkpoint(path).ok());
  ASSERT_TRUE(a.load_checkpoint(path).ok());
  EXPECT_EQ(a.threads(), 2);
}

TEST(Agent, CheckpointOfAnotherShapeIsRefusedAndChangesNothing) {
  const TqcOptions o = small_options();
  Agent a = make(o);
  const std::string path = testing::TempDir() + "tqc_shape.ckpt";
  ASSERT_TRUE(a.save_checkpoint(path).ok());
  TqcOptions wider = o;
  wider.critic_hidden = {64, 32};
  Agent b = make(wider);
  const auto before = all_params(b, wider);
  const Status s = b.load_checkpoint(path);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("shape"), std::string::npos) << s.message();
  EXPECT_EQ(all_params(b, wider), before);
  EXPECT_FALSE(b.load_checkpoint(testing::TempDir() + "missing.ckpt").ok());
}

// Prioritized replay: weights of exactly 1 are the unweighted update bit for bit, TD errors or not.
TEST(Agent, WeightsOfOneAreTheUnweightedUpdate) {
  const TqcOptions o = small_options();
  BatchMaker bm(o);
  Agent plain = make(o), weighted = make(o);
  const std::vector<float> ones(o.batch_size, 1.0f);
  std::vector<float> td(o.batch_size);
  UpdateStats a, b;
  for (int k = 0; k < 10; ++k) {
    ASSERT_TRUE(plain.update(bm.make(k), &a).ok());
    BatchView v = bm.make(k);
    v.weight = ones.data();
    ASSERT_TRUE(weighted.update(v, &b, td.data()).ok());
    EXPECT_EQ(a.critic_loss, b.critic_loss);
  }
  const auto pa = all_params(plain, o), pb = all_params(weighted, o);
  ASSERT_EQ(pa.size(), pb.size());
  for (std::size_t i = 0; i < pa.size(); ++i) ASSERT_EQ(pa[i], pb[i]) << "parameter " << i;
}

// With every transition terminal the targets are the rewards (no bootstrap): each sample's TD
// error is then mean_{n,i} |r - Q_ni(s, a)|, with the critics before the update.
TEST(Agent, TdErrorIsTheMeanAbsoluteQuantileError) {
  const TqcOptions o = small_options();
  BatchMaker bm(o);
  Agent agent = make(o);
  BatchView v = bm.make(3);
  std::fill(bm.terminal.begin(), bm.terminal.end(), 1.0f);
  const int B = o.batch_size;
  nn::Matrix<float> sa(o.obs_size + o.act_size, B);
  sa.topRows(o.obs_size) = nn::ConstMatrixMap<float>(v.obs, o.obs_size, B);
  sa.bottomRows(o.act_size) = nn::ConstMatrixMap<float>(v.act, o.act_size, B);
  std::vector<double> expect(B, 0.0);
  for (int n = 0; n < o.n_critics; ++n) {
    const nn::Matrix<float> q = agent.critic(n).forward(sa);
    for (int j = 0; j < B; ++j)
      for (int i = 0; i < o.n_quantiles; ++i)
        expect[j] += std::abs(static_cast<double>(v.reward[j]) - q(i, j)) / (o.n_critics * o.n_quantiles);
  }
  std::vector<float> td(B);
  ASSERT_TRUE(agent.update(v, nullptr, td.data()).ok());
  for (int j = 0; j < B; ++j) EXPECT_NEAR(td[j], expect[j], 1e-5 * (1 + expect[j])) << j;
}

// The weights scale each sample's critic loss: all 2 doubles the loss; a weight of 0 takes the
// sample out of the critic step (its reward no longer matters to any parameter).
TEST(Agent, WeightsScaleEachSamplesCriticLoss) {
  const TqcOptions o = small_options();
  BatchMaker bm(o);
  const int B = o.batch_size;
  UpdateStats one, two;
  Agent a = make(o), b = make(o);
  ASSERT_TRUE(a.update(bm.make(0), &one).ok());
  const std::vector<float> twos(B, 2.0f);
  BatchView v = bm.make(0);
  v.weight = twos.data();
  ASSERT_TRUE(b.update(v, &two).ok());
  EXPECT_EQ(two.critic_loss, 2.0f * one.critic_loss);

  // Adam's first step is lr sign(g): two plain updates first, so that the tested (third) step
  // depends on the gradients' magnitudes too.
  std::vector<float> w(B, 1.0f);
  w[0] = 0.0f;
  auto third = [&](bool zero_weight, float extra_reward) {
    Agent x = make(o);
    for (int k = 0; k < 2; ++k) EXPECT_TRUE(x.update(bm.make(10 + k)).ok());
    BatchView t = bm.make(1);
    bm.reward[0] += extra_reward;
    if (zero_weight) t.weight = w.data();
    EXPECT_TRUE(x.update(t).ok());
    return all_params(x, o);
  };
  EXPECT_EQ(third(true, 0.0f), third(true, 100.0f));
  // And without the weights the same change of reward does change the critics.
  EXPECT_NE(third(false, 0.0f), third(false, 100.0f));
}

TEST(Agent, NegativeOrNonFiniteWeightsAreRefused) {
  const TqcOptions o = small_options();
  BatchMaker bm(o);
  Agent agent = make(o);
  std::vector<float> w(o.batch_size, 1.0f);
  w[5] = -0.5f;
  BatchView v = bm.make(0);
  v.weight = w.data();
  const Status s = agent.update(v);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("importance weight 5"), std::string::npos) << s.message();
  w[5] = NAN;
  EXPECT_FALSE(agent.update(v).ok());
  EXPECT_EQ(agent.updates(), 0);
}

}  // namespace
}  // namespace rdip::tqc
