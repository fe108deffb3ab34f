// cli/env_options.h: env_argv writes exactly what add_env_options reads back, field by field, for
// the defaults and for options that differ from them in every field; apply_env sets what the
// options carry and refuses bad pairs naming the options; env_args_of inverts it.
#include "cli/env_options.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include "test_util/parse_refused.h"

namespace rdip::cli {
namespace {

EnvArgs parsed(const std::vector<std::string>& argv) {
  EnvArgs a;
  CLI::App app;
  add_env_options(app, a);
  std::vector<std::string> reversed(argv.rbegin(), argv.rend());  // CLI11 parses a reversed vector
  app.parse(reversed);
  return a;
}

EnvArgs changed() {
  EnvArgs a;
  a.ep_encoding = "onehot";
  a.reward = "printed";
  a.rate_scale = 0.123456789012345;
  a.max_arm_speed = 17.25;
  a.start_at_equilibrium = 0.3;
  a.start_at_target = 0.45;
  a.target_start_angle = 0.1 / 3;
  a.target_start_rate = 0.75;
  a.fixed_target = 2;
  a.encoders = true;
  a.rates = "compensated";
  a.latency_ms = 3;
  a.param_spread = 0.15;
  a.episode_steps = 321;
  a.params_path = "/tmp/some rig.yaml";
  a.sets = {"M1=0.1", "l2=0.3"};
  return a;
}

void expect_same(const EnvArgs& got, const EnvArgs& want) {
  EXPECT_EQ(got.ep_encoding, want.ep_encoding);
  EXPECT_EQ(got.reward, want.reward);
  EXPECT_EQ(got.rate_scale, want.rate_scale);
  EXPECT_EQ(got.max_arm_speed, want.max_arm_speed);
  EXPECT_EQ(got.start_at_equilibrium, want.start_at_equilibrium);
  EXPECT_EQ(got.start_at_target, want.start_at_target);
  EXPECT_EQ(got.target_start_angle, want.target_start_angle);
  EXPECT_EQ(got.target_start_rate, want.target_start_rate);
  EXPECT_EQ(got.fixed_target, want.fixed_target);
  EXPECT_EQ(got.encoders, want.encoders);
  EXPECT_EQ(got.rates, want.rates);
  EXPECT_EQ(got.latency_ms, want.latency_ms);
  EXPECT_EQ(got.param_spread, want.param_spread);
  EXPECT_EQ(got.episode_steps, want.episode_steps);
  EXPECT_EQ(got.params_path, want.params_path);
  EXPECT_EQ(got.sets, want.sets);
}

TEST(EnvOptions, TheArgvIsReadBackFieldByField) {
  expect_same(parsed(env_argv(EnvArgs{})), EnvArgs{});
  expect_same(parsed(env_argv(changed())), changed());
  const auto argv = env_argv(EnvArgs{});
  for (const char* absent : {"--fixed-target", "--encoders", "--rates", "--params", "--set"})
    EXPECT_EQ(std::count(argv.begin(), argv.end(), absent), 0) << absent;
}

TEST(EnvOptions, ARelativeParameterFileBecomesAbsolute) {
  EXPECT_EQ(parsed({"--params", "rig.yaml"}).params_path, (std::filesystem::current_path() / "rig.yaml").string());
}

TEST(EnvOptions, ApplySetsWhatTheOptionsCarryAndKeepsTheRest) {
  EnvArgs a = changed();
  a.params_path.clear();
  env::EnvOptions e;
  e.seed = 99;
  ASSERT_TRUE(apply_env(a, e).ok());
  EXPECT_EQ(e.ep_encoding, policy::EpEncoding::kOneHot);
  EXPECT_EQ(e.reward, env::RewardForm::kPrinted);
  EXPECT_EQ(e.rate_scale, a.rate_scale);
  EXPECT_EQ(e.limits.max_arm_speed, 17.25);
  EXPECT_EQ(e.start.at_equilibrium, 0.3);
  EXPECT_EQ(e.start.at_target, 0.45);
  EXPECT_EQ(e.start.target_angle, a.target_start_angle);
  EXPECT_EQ(e.start.target_rate, 0.75);
  EXPECT_EQ(e.fixed_target, 2);
  EXPECT_EQ(e.encoders.counts_theta, env::rig_encoders().counts_theta);
  EXPECT_EQ(e.encoders.rates, env::RateEstimate::kCompensated);
  EXPECT_EQ(e.latency_steps, 3);
  EXPECT_EQ(e.param_spread, 0.15);
  EXPECT_EQ(e.episode_steps, 321);
  EXPECT_DOUBLE_EQ(e.params.M1, 0.1);
  EXPECT_DOUBLE_EQ(e.params.l2, 0.3);
  EXPECT_EQ(e.seed, 99u);  // not the options'
  expect_same(env_args_of(e), [&] {
    EnvArgs back = a;
    back.sets.clear();  // the parameters are the caller's to write (a file)
    return back;
  }());
}

TEST(EnvOptions, BadPairsAndFilesAreRefusedNamingTheOptions) {
  const auto refused = [](EnvArgs a) {
    env::EnvOptions e;
    const Status s = apply_env(a, e);
    EXPECT_FALSE(s.ok());
    return s.ok() ? std::string() : s.message();
  };
  EnvArgs shares;
  shares.start_at_equilibrium = 0.75, shares.start_at_target = 0.5;
  EXPECT_NE(refused(shares).find("--start-at-equilibrium (0.75) + --start-at-target (0.5) must be at most 1"), std::string::npos);
  EnvArgs rates;
  rates.rates = "difference";
  EXPECT_NE(refused(rates).find("--rates difference needs --encoders"), std::string::npos);
  EnvArgs latency;
  latency.latency_ms = 10;
  EXPECT_NE(refused(latency).find("--latency-ms must be in [0, 9]"), std::string::npos);
  EnvArgs file;
  file.params_path = "/nonexistent/rig.yaml";
  EXPECT_NE(refused(file).find("/nonexistent/rig.yaml"), std::string::npos);
  EnvArgs set;
  set.sets = {"NOPE=1"};
  EXPECT_NE(refused(set).find("NOPE"), std::string::npos);
}

TEST(EnvOptions, ABadValueNamesTheFlag) {
  rdip::test::expect_parse_refused([](const std::vector<std::string>& argv) { parsed(argv); }, {
                                {{"--ep-encoding", "binary"}, "--ep-encoding"},
                                {{"--fixed-target", "4"}, "--fixed-target"},
                                {{"--param-spread", "1"}, "--param-spread"},
                                {{"--episode-steps", "0"}, "--episode-steps"}});
}

}  // namespace
}  // namespace rdip::cli
