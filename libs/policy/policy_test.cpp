#include "policy/policy.h"

#include <gtest/gtest.h>

#include <fstream>

#include "core/binary_io.h"
#include "core/rng.h"

namespace rdip::policy {
namespace {

// A network with PyTorch's default initialisation, as a producer would hand it over.
Policy random_policy(const PolicyInfo& info = {}) {
  nn::Mlp<float> mlp({4, {16, 8}, 2}, 1);
  Rng rng(5);
  mlp.init_pytorch_default(rng);
  return Policy::from_mlp(std::move(mlp), info);
}

TEST(Policy, RoundTripsItsNetworkAndInfo) {
  PolicyInfo info;
  info.ep_encoding = EpEncoding::kOneHot;
  info.rate_scale = 0.1f;
  info.u_max = 40.0f;
  info.notes = "test export";
  Policy policy = random_policy(info);
  const std::string path = testing::TempDir() + "policy_test.rdpol";
  ASSERT_TRUE(policy.save(path).ok());
  auto loaded = Policy::load(path);
  ASSERT_TRUE(loaded.ok()) << loaded.message();
  EXPECT_EQ(loaded->obs_size(), 4);
  EXPECT_EQ(loaded->act_size(), 2);
  EXPECT_EQ(loaded->info().ep_encoding, EpEncoding::kOneHot);
  EXPECT_EQ(loaded->info().rate_scale, 0.1f);
  EXPECT_EQ(loaded->info().u_max, 40.0f);
  EXPECT_EQ(loaded->info().notes, "test export");
  EXPECT_EQ(loaded->serialize(), policy.serialize());
  const float obs[12] = {0.1f, -0.2f, 0.3f, 1.0f, 0.5f, 0.5f, -1.0f, 2.0f, 0, 0, 0, 0};
  float a[6], b[6];
  policy.act(obs, 3, a);
  loaded->act(obs, 3, b);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(a[i], b[i]);
}

TEST(Policy, ZeroPolicyAlwaysActsZeroAndRoundTrips) {
  const std::string path = testing::TempDir() + "policy_zero.rdpol";
  ASSERT_TRUE(Policy::zero(4, 2).save(path).ok());
  auto p = Policy::load(path);
  ASSERT_TRUE(p.ok()) << p.message();
  EXPECT_EQ(p->obs_size(), 4);
  EXPECT_EQ(p->act_size(), 2);
  const float obs[8] = {5, -3, 0.5f, 1, -7, 2, 0, 9};
  float a[4] = {1, 1, 1, 1};
  p->act(obs, 2, a);
  for (float v : a) EXPECT_EQ(v, 0.0f);
}

TEST(Policy, CorruptTruncatedOrForeignFilesAreClearErrors) {
  const std::string path = testing::TempDir() + "policy_corrupt.rdpol";
  ASSERT_TRUE(random_policy().save(path).ok());
  auto bytes = std::move(read_file(path)).value();

  auto expect_error = [&](std::vector<std::uint8_t> b, const std::string& text) {
    const std::string p = testing::TempDir() + "policy_bad.rdpol";
    ASSERT_TRUE(write_file_atomically(p, b).ok());
    auto r = Policy::load(p);
    ASSERT_FALSE(r.ok()) << text;
    EXPECT_NE(r.message().find(text), std::string::npos) << r.message();
  };
  auto flipped = bytes;
  flipped[40] ^= 0x10;
  expect_error(flipped, "checksum mismatch");
  expect_error({bytes.begin(), bytes.begin() + bytes.size() / 2}, "checksum mismatch");
  auto foreign = bytes;
  foreign[0] = 'X';
  expect_error(foreign, "bad magic");
  expect_error({1, 2, 3}, "too short");
  EXPECT_FALSE(Policy::load(testing::TempDir() + "no_such.rdpol").ok());
}

}  // namespace
}  // namespace rdip::policy
