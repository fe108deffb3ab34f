#include "model/cvode_check.h"

#include <gtest/gtest.h>

namespace rdip::model {
namespace {

const Coefficients kH = coefficients(Params{});

TEST(CvodeCheck, PaperStepStaysWithinThresholds) {
  auto r = cvode_check(kH, {0, 0.3, -0.2, 1.0, 2.0, -3.0}, {{0.0, 10.0}, {0.5, -20.0}}, 2.0);
  ASSERT_TRUE(r.ok()) << r.message();
  EXPECT_FALSE(r->exceeded);
  EXPECT_EQ(r->time_to_exceed, -1);
  EXPECT_GT(r->max_angle_error, 0.0);  // RK4 is not exact: the comparison really ran
  EXPECT_LT(r->max_angle_error, 1e-3);
  EXPECT_EQ(r->samples, 2001);
}

TEST(CvodeCheck, CoarseStepIsFlaggedWithTheTimeItParts) {
  DivergenceOptions o;
  o.dt = 0.02;
  o.sample = 0.02;
  auto r = cvode_check(kH, {1.0, 2.0, -2.5, -4.0, 6.0, 10.0}, {{0.0, -30.0}, {1.2, 40.0}}, 4.0, o);
  ASSERT_TRUE(r.ok()) << r.message();
  EXPECT_TRUE(r->exceeded);
  EXPECT_GT(r->time_to_exceed, 0.0);
  EXPECT_LT(r->time_to_exceed, 4.0);
  EXPECT_GT(std::max(r->max_angle_error, r->max_rate_error), 1e-3);
}

TEST(CvodeCheck, BadInputIsAnError) {
  auto r = cvode_check(kH, {}, {{0.0, 1.0}, {0.0005, 2.0}}, 1.0);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("multiple of dt"), std::string::npos) << r.message();
}

}  // namespace
}  // namespace rdip::model
