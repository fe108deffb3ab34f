#include "model/params.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>

namespace rdip::model {
namespace {

TEST(Params, DefaultsAreTable2AsCorrected) {
  const Params p;
  EXPECT_EQ(p.Ixx1, 1.0415e-3);
  EXPECT_EQ(p.Ixx2, 8.8210e-4);
  EXPECT_EQ(p.Iyy1, 4.3569e-3);
  EXPECT_EQ(p.Iyy2, 4.9793e-3);
  EXPECT_EQ(p.Izz1, 3.3179e-3);
  EXPECT_EQ(p.Izz2, 4.8178e-3);
  EXPECT_EQ(p.Ixz1, 3.7770e-4);
  EXPECT_EQ(p.Ixz2, 1.9823e-4);
  EXPECT_EQ(p.M1, 0.187);
  EXPECT_EQ(p.M2, 0.132);
  EXPECT_EQ(p.L1, 0.1645);
  EXPECT_EQ(p.c1, 2.41e-6);
  EXPECT_EQ(p.c2, 1.09e-6);
  EXPECT_TRUE(validate(p).empty());
}

TEST(Params, YamlRoundTripIsExact) {
  Params p;
  p.M1 = 0.1234567890123;
  p.c2 = 3.3e-7;
  auto back = parse_params_yaml(to_yaml(p));
  ASSERT_TRUE(back.ok()) << back.message();
  for (const auto& f : param_fields()) EXPECT_EQ(p.*f.member, back.value().*f.member) << f.name;
}

TEST(Params, YamlOverridesOnlyGivenKeys) {
  auto p = parse_params_yaml("M1: 0.2\nc1: 0\n");
  ASSERT_TRUE(p.ok()) << p.message();
  EXPECT_EQ(p->M1, 0.2);
  EXPECT_EQ(p->c1, 0.0);
  EXPECT_EQ(p->M2, Params{}.M2);
}

TEST(Params, UnknownKeyIsNamed) {
  auto p = parse_params_yaml("M3: 1.0\n", "x.yaml");
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.message().find("unknown parameter 'M3'"), std::string::npos) << p.message();
  EXPECT_NE(p.message().find("x.yaml"), std::string::npos);
}

TEST(Params, NonNumericAndBadYamlAreErrors) {
  auto a = parse_params_yaml("M1: heavy\n");
  ASSERT_FALSE(a.ok());
  EXPECT_NE(a.message().find("'M1' must be a number"), std::string::npos) << a.message();
  auto b = parse_params_yaml("M1: [1, 2\n");
  ASSERT_FALSE(b.ok());
  EXPECT_NE(b.message().find("not valid YAML"), std::string::npos) << b.message();
  auto c = parse_params_yaml("- 1\n- 2\n");
  ASSERT_FALSE(c.ok());
  // A folder or an empty file given as the parameter file is an error, not Table 2.
  const std::string folder = testing::TempDir();
  auto dir = load_params_yaml(folder);
  ASSERT_FALSE(dir.ok());
  EXPECT_NE(dir.message().find("is a folder"), std::string::npos) << dir.message();
  const std::string empty = testing::TempDir() + "params_test_empty.yaml";
  std::ofstream(empty) << "\n";
  auto none = load_params_yaml(empty);
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.message().find("is empty (leave --params out for Table 2)"), std::string::npos) << none.message();
  std::remove(empty.c_str());
  auto twice = parse_params_yaml("M1: 0.2\nc1: 0\nM1: 0.3\n", "p.yaml");
  ASSERT_FALSE(twice.ok());
  EXPECT_NE(twice.message().find("p.yaml: parameter 'M1' is given twice"), std::string::npos) << twice.message();
}

TEST(Params, ValidationNamesTheField) {
  struct Case {
    const char* name;
    double value;
    const char* expect;
  };
  const Case cases[] = {
      {"M2", -0.1, "M2 must be > 0"},   {"Ixx1", 0.0, "Ixx1 must be > 0"},
      {"l2", 0.0, "l2 must be > 0"},    {"c1", -1e-6, "c1 must be >= 0"},
      {"g", 0.0, "g must be > 0"},
      {"Iyy2", std::numeric_limits<double>::quiet_NaN(), "Iyy2 must be finite"},
      {"R1", std::numeric_limits<double>::infinity(), "R1 must be finite"},
  };
  for (const auto& c : cases) {
    Params p;
    p.*find_field(c.name)->member = c.value;
    const auto problems = validate(p);
    ASSERT_EQ(problems.size(), 1u) << c.name;
    EXPECT_NE(problems[0].find(c.expect), std::string::npos) << problems[0];
  }
}

TEST(Params, ProductsOfInertiaMayBeNegative) {
  Params p;
  p.Ixz1 = -1e-4;
  EXPECT_TRUE(validate(p).empty());
}

TEST(Params, SetParam) {
  Params p;
  ASSERT_TRUE(set_param(p, "c1=0").ok());
  EXPECT_EQ(p.c1, 0.0);
  ASSERT_TRUE(set_param(p, "L1=1e-1").ok());
  EXPECT_EQ(p.L1, 0.1);
  auto s = set_param(p, "foo=1");
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("unknown parameter 'foo'"), std::string::npos);
  EXPECT_FALSE(set_param(p, "M1").ok());
  EXPECT_FALSE(set_param(p, "M1=abc").ok());
  EXPECT_FALSE(set_param(p, "M1=").ok());
}

TEST(Params, LoadFromFile) {
  const std::string path = testing::TempDir() + "params_test.yaml";
  std::ofstream(path) << "M1: 0.19\n";
  auto p = load_params_yaml(path);
  ASSERT_TRUE(p.ok()) << p.message();
  EXPECT_EQ(p->M1, 0.19);
  EXPECT_FALSE(load_params_yaml("/nonexistent/params.yaml").ok());
}

TEST(Params, FromOptionsLoadsTheFileThenAppliesTheSetsInOrder) {
  const std::string path = testing::TempDir() + "params_from_options.yaml";
  std::ofstream(path) << "M1: 0.19\nc1: 1e-5\n";
  Params base;
  base.M2 = 0.5;  // kept without a file, replaced (by Table 2 over the file) with one
  auto without_file = params_from_options("", {"c1=0", "c1=2e-6"}, base);
  ASSERT_TRUE(without_file.ok()) << without_file.message();
  EXPECT_EQ(without_file->M2, 0.5);
  EXPECT_EQ(without_file->c1, 2e-6);
  auto with_file = params_from_options(path, {"M1=0.2"}, base);
  ASSERT_TRUE(with_file.ok()) << with_file.message();
  EXPECT_EQ(with_file->M1, 0.2);
  EXPECT_EQ(with_file->c1, 1e-5);
  EXPECT_EQ(with_file->M2, Params{}.M2);
}

TEST(Params, FromOptionsNamesTheFileOrTheAssignment) {
  auto missing = params_from_options("/nonexistent/params.yaml", {});
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.message().find("/nonexistent/params.yaml"), std::string::npos) << missing.message();
  auto bad_set = params_from_options("", {"c1=0", "mass=1"});
  ASSERT_FALSE(bad_set.ok());
  EXPECT_NE(bad_set.message().find("unknown parameter 'mass'"), std::string::npos) << bad_set.message();
}

TEST(Params, CoefficientsOfEq3) {
  const Params p;
  const Coefficients h = coefficients(p);
  EXPECT_DOUBLE_EQ(h.h4, p.M2 * p.L1 * p.l2);
  EXPECT_DOUBLE_EQ(h.h7, p.M2 * p.g * p.l2);
  EXPECT_DOUBLE_EQ(h.h1, p.M1 * p.l1 * p.r1 + p.M2 * p.L1 * (p.R1 + p.r2) - p.Ixz1);
  EXPECT_GT(h.h3 * h.h6, h.h4 * h.h4);
}

}  // namespace
}  // namespace rdip::model
