#include "core/run_options.h"

#include <gtest/gtest.h>

#include <filesystem>

namespace rdip {
namespace {

TEST(RunOptions, NumbersHaveOneSpelling) {
  EXPECT_EQ(canonical_value("1e-4"), "0.0001");
  EXPECT_EQ(canonical_value("0.0001"), "0.0001");
  EXPECT_EQ(canonical_value("256"), "256");
  EXPECT_EQ(canonical_value("2.50"), "2.5");
  EXPECT_EQ(canonical_value("observer"), "observer");
  EXPECT_EQ(canonical_value("3 "), "3 ");  // not wholly a number: as it is
  // A float given as its 9-digit spelling is the float's shortest one; another float is not.
  EXPECT_EQ(canonical_float_value("0.000300000014"), "0.0003");
  EXPECT_EQ(canonical_float_value("3e-4"), "0.0003");
  EXPECT_NE(canonical_float_value("0.000300000043"), "0.0003");
}

TEST(RunOptions, SavedAndReadBackAndCompared) {
  const std::string path = testing::TempDir() + "run_options_test.args";
  std::filesystem::remove(path);
  EXPECT_FALSE(load_run_options(path).has_value());
  const std::vector<RunOption> saved = {{"--batch", "256", false}, {"--lr", "0.0001", true}, {"--flag", "false", false}};
  ASSERT_TRUE(save_run_options(path, saved).ok());
  const auto back = load_run_options(path);
  ASSERT_TRUE(back.has_value());
  ASSERT_EQ(back->size(), 3u);
  EXPECT_EQ((*back)[0].name, "--batch");
  EXPECT_EQ((*back)[0].value, "256");
  EXPECT_FALSE((*back)[0].given);
  EXPECT_TRUE((*back)[1].given);
  EXPECT_EQ(run_options_difference(*back, saved, path, "none may change"), "");
  // A default given explicitly is no difference; another value is, named with both sides.
  EXPECT_EQ(run_options_difference(*back, {{"--batch", "256", true}, {"--lr", "0.0001", true}, {"--flag", "false", false}},
                                   path, "x"),
            "");
  EXPECT_EQ(run_options_difference(*back, {{"--batch", "64", true}, {"--lr", "0.0001", true}}, path, "only --steps may change"),
            "--resume: the run's options (" + path + ") have '--batch 256' (the default), given '--batch 64': give the "
            "run's options (only --steps may change)");
  // An option one side lacks counts only when the other side gave it.
  EXPECT_EQ(run_options_difference(*back, {{"--batch", "256", false}, {"--lr", "0.0001", true}}, path, "x"), "");
  EXPECT_NE(run_options_difference(*back, {{"--batch", "256", false}, {"--flag", "false", false}}, path, "x"), "");
  EXPECT_NE(run_options_difference(*back, {{"--batch", "256", false}, {"--lr", "0.0001", true}, {"--new", "1", true}}, path, "x"),
            "");
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace rdip
