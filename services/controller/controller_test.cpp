// The controller's service without its main() (controller.h): its config and what it steers with.
#include "controller.h"

#include <gtest/gtest.h>

namespace rdip::controller {
namespace {

TEST(ControllerService, DefaultsAreValidAndABadFieldIsNamed) {
  EXPECT_TRUE(Config{}.validate().empty()) << join_problems(Config{}.validate());
  Config c;
  c.policy = "p.rdpol";  // in lqr mode
  EXPECT_NE(join_problems(c.validate()).find("--policy"), std::string::npos);
  c = Config{};
  c.mode = "policy";
  EXPECT_NE(join_problems(c.validate()).find("--policy FILE"), std::string::npos);
  c = Config{};
  c.domain = 300;
  EXPECT_NE(join_problems(c.validate()).find("domain"), std::string::npos);
}

TEST(ControllerService, SteersWithTheLqrInLqrMode) {
  auto s = make_steering(Config{});
  ASSERT_TRUE(s) << s.message();
  EXPECT_FALSE(s->policy.has_value());
  EXPECT_FALSE(s->planner.has_value());
}

TEST(ControllerService, APolicyThatCannotBeReadIsAnError) {
  Config c;
  c.mode = "policy";
  c.policy = "/nonexistent/policy.rdpol";
  ASSERT_TRUE(c.validate().empty());
  auto s = make_steering(c);
  ASSERT_FALSE(s);
  EXPECT_NE(s.message().find("/nonexistent/policy.rdpol"), std::string::npos) << s.message();
}

TEST(ControllerService, TheShippedPolicyFitsAndPlans) {
  Config c;
  c.mode = "policy";
  c.policy = RDIP_SOURCE_DIR "/policies/rdip.rdpol";
  c.plan = true;
  c.planning.samples = 4, c.planning.horizon = 5;
  ASSERT_TRUE(c.validate().empty()) << join_problems(c.validate());
  auto s = make_steering(c);
  ASSERT_TRUE(s) << s.message();
  EXPECT_TRUE(s->policy.has_value());
  EXPECT_TRUE(s->planner.has_value());
}

}  // namespace
}  // namespace rdip::controller
