#include "policy/onnx.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/rng.h"

namespace rdip::policy {
namespace {

namespace fs = std::filesystem;

// A network with PyTorch's default initialisation, one action, as a producer would hand it over.
Policy random_policy(int obs, std::vector<int> hidden, std::uint64_t seed) {
  nn::Mlp<float> mlp({obs, {hidden.begin(), hidden.end()}, 1}, 1);
  Rng rng(seed);
  mlp.init_pytorch_default(rng);
  PolicyInfo info;
  info.ep_encoding = EpEncoding::kOneHot;
  info.rate_scale = 0.1f;
  info.notes = "onnx test";
  return Policy::from_mlp(std::move(mlp), info);
}

std::vector<float> observations(int obs, int n) {
  Rng r(7);
  std::vector<float> x(static_cast<std::size_t>(obs * n));
  for (float& v : x) v = static_cast<float>(r.uniform(-3, 3));
  return x;
}

TEST(PolicyOnnx, TheStoredGraphGivesThePolicysActions) {
  auto policy = random_policy(13, {64, 64}, 3);
  const auto path = (fs::temp_directory_path() / "rdip_policy_test.onnx").string();
  ASSERT_TRUE(export_onnx(policy, path));
  auto onnx = OnnxPolicy::load(path);
  ASSERT_TRUE(onnx) << onnx.message();
  EXPECT_EQ(onnx->obs_size(), 13);
  EXPECT_EQ(onnx->act_size(), 1);
  EXPECT_EQ(onnx->opset(), 13);
  EXPECT_EQ(onnx->metadata().at("ep_encoding"), "onehot");
  EXPECT_EQ(onnx->metadata().at("rate_scale"), "0.100000001");
  EXPECT_EQ(onnx->metadata().at("u_max"), "50");
  const int n = 1000;
  const auto x = observations(13, n);
  std::vector<float> want(n), got(n);
  policy.act(x.data(), n, want.data());
  onnx->act(x.data(), n, got.data());
  double worst = 0, spread = 0;
  for (int k = 0; k < n; ++k) worst = std::max(worst, static_cast<double>(std::abs(want[k] - got[k]))),
                              spread = std::max(spread, static_cast<double>(std::abs(want[k])));
  EXPECT_LT(worst, 1e-5);
  EXPECT_GT(spread, 0.05);  // the actions are not all ~0: the comparison means something

  // Another policy's graph gives other actions: the comparison can fail.
  ASSERT_TRUE(export_onnx(random_policy(13, {64, 64}, 4), path));
  auto other = OnnxPolicy::load(path);
  ASSERT_TRUE(other);
  other->act(x.data(), n, got.data());
  worst = 0;
  for (int k = 0; k < n; ++k) worst = std::max(worst, static_cast<double>(std::abs(want[k] - got[k])));
  EXPECT_GT(worst, 1e-2);
  fs::remove(path);
}

TEST(PolicyOnnx, BadFilesAreRefusedWithTheReason) {
  const auto path = (fs::temp_directory_path() / "rdip_policy_bad.onnx").string();
  { std::ofstream(path) << "not a model"; }
  auto r = OnnxPolicy::load(path);
  ASSERT_FALSE(r);
  EXPECT_NE(r.message().find(path), std::string::npos) << r.message();
  auto missing = OnnxPolicy::load(path + ".missing");
  ASSERT_FALSE(missing);
  fs::remove(path);
}

}  // namespace
}  // namespace rdip::policy
