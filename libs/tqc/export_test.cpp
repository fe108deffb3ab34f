#include "tqc/export.h"

#include <gtest/gtest.h>

#include "tqc/agent.h"

namespace rdip::tqc {
namespace {

TEST(Export, ExportedPolicyActsAsTheAgentsDeterministicActor) {
  const TqcOptions o{.obs_size = 4, .act_size = 2, .actor_hidden = {16, 8}, .critic_hidden = {8}, .batch_size = 4, .seed = 5};
  Agent agent = std::move(Agent::create(o)).value();
  policy::PolicyInfo info;
  info.ep_encoding = policy::EpEncoding::kOneHot;
  info.rate_scale = 0.1f;
  info.notes = "test export";
  const std::string path = testing::TempDir() + "export_test.rdpol";
  ASSERT_TRUE(export_policy(agent, info).save(path).ok());
  auto loaded = policy::Policy::load(path);
  ASSERT_TRUE(loaded.ok()) << loaded.message();
  EXPECT_EQ(loaded->obs_size(), 4);
  EXPECT_EQ(loaded->act_size(), 2);
  EXPECT_EQ(loaded->info().ep_encoding, policy::EpEncoding::kOneHot);
  EXPECT_EQ(loaded->info().rate_scale, 0.1f);
  EXPECT_EQ(loaded->info().notes, "test export");
  const float obs[12] = {0.1f, -0.2f, 0.3f, 1.0f, 0.5f, 0.5f, -1.0f, 2.0f, 0, 0, 0, 0};
  float a[6], b[6];
  Rng unused(0);
  agent.act(obs, 3, a, true, unused);
  loaded->act(obs, 3, b);
  for (int i = 0; i < 6; ++i) EXPECT_FLOAT_EQ(a[i], b[i]);
}

}  // namespace
}  // namespace rdip::tqc
