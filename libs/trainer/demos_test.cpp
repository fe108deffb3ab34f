#include "trainer/demos.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/binary_io.h"
#include "replay/replay_store.h"
#include "trainer/learn_step.h"
#include "tqc/agent.h"

namespace rdip::trainer {
namespace {

Demos three(int obs_size) {
  Demos d;
  d.obs_size = obs_size, d.ep_encoding = policy::EpEncoding::kOneHot, d.rate_scale = 0.1, d.notes = "test";
  d.environment = environment_key(env::EnvOptions{});
  std::vector<float> o(obs_size), n(obs_size);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < obs_size; ++j) o[j] = float(i + j), n[j] = float(i - j);
    const float a = 0.5f * i;
    d.add(o.data(), &a, 0.25f * i, n.data(), i == 2);
  }
  return d;
}

TEST(Demos, RoundTripsExactly) {
  const std::string f = testing::TempDir() + "demos_round.bin";
  const Demos d = three(16);
  ASSERT_TRUE(save_demos(f, d).ok());
  auto r = load_demos(f);
  ASSERT_TRUE(r.ok()) << r.message();
  EXPECT_EQ(r->size(), 3u);
  EXPECT_EQ(r->obs, d.obs);
  EXPECT_EQ(r->act, d.act);
  EXPECT_EQ(r->reward, d.reward);
  EXPECT_EQ(r->next_obs, d.next_obs);
  EXPECT_EQ(r->terminal, d.terminal);
  EXPECT_EQ(r->notes, "test");
  EXPECT_EQ(r->environment, d.environment);
  EXPECT_EQ(r->ep_encoding, policy::EpEncoding::kOneHot);
  EXPECT_DOUBLE_EQ(r->rate_scale, 0.1);
}

// The checksum follows the contents (the trainer compares two reads of a file by it): a round
// trip keeps it, any changed value at the same size changes it.
TEST(Demos, ChecksumChangesWithAnyValueAtTheSameSize) {
  const std::string f = testing::TempDir() + "demos_sum.bin";
  const Demos d = three(4);
  ASSERT_TRUE(save_demos(f, d).ok());
  EXPECT_EQ(load_demos(f)->checksum(), d.checksum());
  for (std::vector<float> Demos::*v : {&Demos::obs, &Demos::act, &Demos::reward, &Demos::next_obs,
                                       &Demos::terminal, &Demos::label}) {
    Demos e = d;
    (e.*v)[1] += 0.5f;
    EXPECT_NE(e.checksum(), d.checksum());
  }
}

TEST(Demos, KeepsLabelsApartFromTheActions) {
  const std::string f = testing::TempDir() + "demos_labels.bin";
  Demos d = three(4);
  EXPECT_EQ(d.label, d.act);  // no label given: the action is the label
  const float o[4] = {1, 2, 3, 4}, a = 0.25f, l = -0.75f;
  d.add(o, &a, 1.0f, o, false, &l);
  d.labels_only = true;
  ASSERT_TRUE(save_demos(f, d).ok());
  auto r = load_demos(f);
  ASSERT_TRUE(r.ok()) << r.message();
  EXPECT_TRUE(r->labels_only);
  EXPECT_EQ(r->act, (std::vector<float>{0.0f, 0.5f, 1.0f, 0.25f}));
  EXPECT_EQ(r->label, (std::vector<float>{0.0f, 0.5f, 1.0f, -0.75f}));
}

// A version-2 file (before labels): its actions are its labels, and it is not labels-only.
TEST(Demos, ReadsVersionTwoWithTheActionsAsLabels) {
  const std::string f = testing::TempDir() + "demos_v2.bin";
  const Demos d = three(4);
  BinaryWriter w;
  for (char c : std::string("RDIPDEMO")) w.put(c);
  w.put<std::uint32_t>(2);
  w.put<std::int32_t>(4);
  w.put<std::int32_t>(1);
  w.put<std::uint32_t>(1);
  w.put<double>(0.1);
  w.put<double>(50.0);
  w.put_string(d.notes);
  w.put_string(d.environment);
  w.put<std::uint64_t>(3);
  for (const auto* v : {&d.obs, &d.act, &d.reward, &d.next_obs, &d.terminal}) w.put_array(v->data(), v->size());
  ASSERT_TRUE(write_file_atomically(f, w.bytes()).ok());
  auto r = load_demos(f);
  ASSERT_TRUE(r.ok()) << r.message();
  EXPECT_FALSE(r->labels_only);
  EXPECT_EQ(r->obs, d.obs);
  EXPECT_EQ(r->label, d.act);
  EXPECT_EQ(r->environment, d.environment);
}

TEST(Demos, RefusesWhatIsNotOneNamingTheFile) {
  const std::string f = testing::TempDir() + "demos_bad.bin";
  std::ofstream(f) << "not a demonstrations file at all";
  auto r = load_demos(f);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find(f), std::string::npos) << r.message();
  EXPECT_NE(r.message().find("not a demonstrations file"), std::string::npos) << r.message();
  // Truncated: the header says more transitions than follow.
  ASSERT_TRUE(save_demos(f, three(16)).ok());
  auto bytes = read_file(f);
  ASSERT_TRUE(bytes.ok());
  bytes->resize(bytes->size() - 20);
  ASSERT_TRUE(write_file_atomically(f, *bytes).ok());
  EXPECT_FALSE(load_demos(f).ok());
  // A non-finite value.
  Demos d = three(16);
  d.reward[1] = NAN;
  ASSERT_TRUE(save_demos(f, d).ok());
  auto nf = load_demos(f);
  ASSERT_FALSE(nf.ok());
  EXPECT_NE(nf.message().find("non-finite"), std::string::npos) << nf.message();
}

TEST(Demos, MismatchNamesWhatDiffers) {
  const Demos d = three(16);
  env::EnvOptions e;
  e.ep_encoding = policy::EpEncoding::kOneHot, e.rate_scale = 0.1;
  EXPECT_EQ(d.mismatch(e, 16), "");
  e.rate_scale = static_cast<float>(0.1);  // as a policy file stores it
  EXPECT_EQ(d.mismatch(e, 16), "");
  e.rate_scale = 1.0, e.ep_encoding = policy::EpEncoding::kScalar;
  const std::string m = d.mismatch(e, 13);
  for (const char* w : {"obs_size 16", "EP encoding", "rate_scale"}) EXPECT_NE(m.find(w), std::string::npos) << m;
}

// Transitions of another reward, limit or model are refused, naming the first difference.
TEST(Demos, MismatchNamesADifferentEnvironment) {
  const Demos d = three(16);
  env::EnvOptions e;
  e.ep_encoding = policy::EpEncoding::kOneHot, e.rate_scale = 0.1;
  e.reward = env::RewardForm::kPrinted;
  EXPECT_NE(d.mismatch(e, 16).find("made with 'reward=corrected' where this environment has 'reward=printed'"),
            std::string::npos)
      << d.mismatch(e, 16);
  e.reward = env::RewardForm::kCorrected;
  e.params.M1 *= 1.1;
  EXPECT_NE(d.mismatch(e, 16).find("M1"), std::string::npos) << d.mismatch(e, 16);
  e.params = {};
  e.limits.max_arm_speed = 30;
  EXPECT_NE(d.mismatch(e, 16).find("max_arm_speed=30"), std::string::npos) << d.mismatch(e, 16);
}

// The demonstrations fill the last per_batch columns of every minibatch; the rest are the agent's.
TEST(LearnStep, MixesDemonstrationsIntoTheBatch) {
  tqc::TqcOptions t;
  t.obs_size = 3, t.act_size = 1, t.batch_size = 8, t.actor_hidden = {8}, t.critic_hidden = {8}, t.n_critics = 2;
  t.n_quantiles = 5, t.quantiles_to_drop = 1;
  auto agent = tqc::Agent::create(t);
  ASSERT_TRUE(agent.ok()) << agent.message();
  auto own = replay::ReplayStore::create({3, 1}, 100);
  auto demos = replay::ReplayStore::create({3, 1}, 100);
  ASSERT_TRUE(own.ok() && demos.ok());
  const float o[3] = {0.1f, 0.2f, 0.3f}, a = 0.5f;
  for (int i = 0; i < 10; ++i) {
    ASSERT_TRUE(own->add(o, &a, 0.0f, o, false).ok());
    ASSERT_TRUE(demos->add(o, &a, 7.0f, o, true).ok());
  }
  Rng rng(1);
  LearnBuffers buf;
  for (int step = 0; step < 2; ++step) {  // the second step reuses the grown buffers
    ASSERT_TRUE(learn_step(*own, *agent, rng, {}, buf, nullptr, {&*demos, 3}).ok());
    ASSERT_EQ(buf.batch.size, 8);
    ASSERT_EQ(buf.batch.reward.size(), 8u);
    ASSERT_EQ(buf.batch.obs.size(), 24u);
    for (int j = 0; j < 8; ++j) {
      EXPECT_EQ(buf.batch.reward[j], j < 5 ? 0.0f : 7.0f) << j;
      EXPECT_EQ(buf.batch.terminal[j], j < 5 ? 0.0f : 1.0f) << j;
    }
  }
  EXPECT_EQ(agent->updates(), 2);
}

}  // namespace
}  // namespace rdip::trainer
