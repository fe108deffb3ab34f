#include "core/constants.h"
#include "scenario.h"

#include <gtest/gtest.h>

#include <filesystem>

namespace rdip::scenario {
namespace {

constexpr const char* kGood = R"(
name: t
duration: 4
initial_state: [0, 0.05, 0, 0, 0, 0]
events:
  - {at: 2.0, impulse: {dalpha: 1.0}}
  - {at: 0.0, target: 3}
checks:
  - {kind: stay, target: 3, from: 0.5, duration: 1.0, tolerance: 0.1}
  - {kind: recover, target: 3, after: 2.0, within: 1.0, hold: 0.5}
  - {kind: reach, target: 3, from: 0, within: 1}
)";

TEST(Scenario, ParsesAndSortsEvents) {
  auto s = parse_scenario(kGood);
  ASSERT_TRUE(s) << s.message();
  EXPECT_EQ(s->events.size(), 2u);
  EXPECT_EQ(s->events[0].target, 3);
  EXPECT_DOUBLE_EQ(*s->events[1].impulse_dalpha, 1.0);
  EXPECT_FALSE(s->events[1].impulse_dbeta);
  ASSERT_EQ(s->checks.size(), 3u);
  EXPECT_EQ(s->checks[1].kind, Check::Kind::kRecover);
  EXPECT_DOUBLE_EQ(s->checks[1].from, 2.0);
  ASSERT_TRUE(s->initial_state);
  EXPECT_DOUBLE_EQ(s->initial_state->alpha, 0.05);
}

void expect_error(const std::string& text, const std::string& fragment) {
  auto s = parse_scenario(text, "bad.yaml");
  ASSERT_FALSE(s) << text;
  EXPECT_NE(s.message().find(fragment), std::string::npos) << s.message();
  EXPECT_EQ(s.message().rfind("bad.yaml", 0), 0u) << s.message();
}

TEST(Scenario, BadFilesAreRejectedNamingTheField) {
  expect_error("name: [unclosed", "not valid YAML");
  expect_error("- 1\n- 2\n", "a scenario is a YAML map");
  expect_error("name: x\nduration: 5\nbogus: 1\n", "unknown key 'bogus'");
  expect_error("name: x\n", "scenario.duration is required");
  expect_error("name: x\nduration: -1\n", "scenario.duration = -1 is outside");
  expect_error("name: x\nduration: 5\nevents: [{at: 9, target: 1}]\n", "events[0].at = 9 is outside [0, 5]");
  expect_error("name: x\nduration: 5\nevents: [{at: 1, target: 7}]\n", "events[0].target = 7");
  expect_error("name: x\nduration: 5\nevents: [{at: 1}]\n", "events[0] does nothing");
  expect_error("name: x\nduration: 5\nchecks: [{kind: hover, target: 1, from: 0}]\n", "checks[0].kind must be reach, stay, recover or quiet");
  expect_error("name: x\nduration: 5\nchecks: [{kind: stay, target: 1, from: 4, duration: 3}]\n", "past the scenario's end");
  expect_error("name: x\nduration: 5\nchecks: [{kind: reach, target: 1, from: 0}]\n", "checks[0].within is required");
  expect_error("name: x\nduration: 5\nevents: [{at: x, target: 1}]\n", "events[0].at must be a number");
  expect_error("name: x\nduration: 5\ninitial_state: [1, 2]\n", "initial_state must be");
  expect_error("name: x\nduration: 5\ninitial_state: [0, .nan, 0, 0, 0, 0]\n", "initial_state must be finite numbers");
  expect_error("name: x\nduration: 5\nduration: 6\n", "scenario: key 'duration' given twice");
  expect_error("name: x\nduration: 5\nchecks: [{kind: stay, target: 1, from: 0, duration: 2, within: 1}]\n",
               "checks[0] (stay): unknown key 'within'");
  expect_error("name: x\nduration: 5\nchecks: [{kind: reach, target: 1, from: 0, within: 2, duration: 1}]\n",
               "checks[0] (reach): unknown key 'duration'");
  EXPECT_FALSE(load_scenario("/nonexistent/s.yaml"));
}

std::vector<Sample> trace(double settle_at, double disturb_at, double recover_at) {
  std::vector<Sample> run;
  for (int k = 0; k <= 4000; ++k) {
    const double t = 1e-3 * k;
    double err = t < settle_at ? 0.3 : 0.01;
    if (t >= disturb_at && t < recover_at) err = 0.5;
    run.push_back({t, {0.0, err, -err, 0, 0, 0}, 0.0, 1, 0});
  }
  return run;
}

TEST(Scenario, ChecksEvaluateReachStayAndRecover) {
  const auto s = parse_scenario(kGood);
  ASSERT_TRUE(s);
  auto good = trace(0.3, 2.0, 2.4);
  for (const auto& c : s->checks) EXPECT_TRUE(evaluate(c, good).passed) << evaluate(c, good).detail;
  auto slow = trace(0.3, 2.0, 3.5);  // recovers after 1.5 s: too late
  EXPECT_FALSE(evaluate(s->checks[1], slow).passed);
  auto late = trace(0.8, 5.0, 5.0);  // settles after the stay window opens
  EXPECT_FALSE(evaluate(s->checks[0], late).passed);
  EXPECT_TRUE(evaluate(s->checks[2], late).passed);
  EXPECT_NEAR(ep_error({0, kTwoPi + 0.2, 0, 0, 0, 0}, 3), 0.2, 1e-9);
}

// The input's quietness over a window (issue 26): its standard deviation and, when asked, the
// rms of its rate of change; a chattering hold fails, a steady offset does not.
TEST(Scenario, QuietCheckMeasuresTheInputsSpreadAndRate) {
  const auto s = parse_scenario(
      "name: q\nduration: 4\nchecks:\n"
      "  - {name: EP3 quiet, kind: quiet, from: 1, duration: 2, max_std: 1.0}\n"
      "  - {kind: quiet, from: 1, duration: 2, max_std: 1.0, max_rate_rms: 100}\n");
  ASSERT_TRUE(s) << s.message();
  ASSERT_EQ(s->checks.size(), 2u);
  EXPECT_EQ(s->checks[0].name, "EP3 quiet");
  EXPECT_EQ(s->checks[1].name, "quiet");
  auto run_with = [](double offset, double chatter) {
    std::vector<Sample> run;
    for (int k = 0; k <= 4000; ++k) {
      const double t = 1e-3 * k;
      run.push_back({t, {}, offset + chatter * ((k % 2) ? 1.0 : -1.0), 1, 0});  // +-chatter every 1 ms
    }
    return run;
  };
  const auto steady = run_with(5.0, 0.0), small = run_with(5.0, 0.5), loud = run_with(0.0, 2.0);
  EXPECT_TRUE(evaluate(s->checks[0], steady).passed) << evaluate(s->checks[0], steady).detail;
  EXPECT_TRUE(evaluate(s->checks[0], small).passed);   // std 0.5
  EXPECT_FALSE(evaluate(s->checks[0], loud).passed);   // std 2
  EXPECT_FALSE(evaluate(s->checks[1], small).passed);  // changes by 1 rad/s^2 every ms: rate rms 1000
  EXPECT_NE(evaluate(s->checks[0], loud).detail.find("u std 2 rad/s^2 (at most 1)"), std::string::npos)
      << evaluate(s->checks[0], loud).detail;
  expect_error("name: x\nduration: 5\nchecks: [{kind: quiet, from: 0, duration: 2, max_std: 1, target: 3}]\n",
               "checks[0] (quiet): unknown key 'target'");
  expect_error("name: x\nduration: 5\nchecks: [{kind: quiet, from: 0, duration: 2}]\n", "max_std");
  expect_error("name: x\nduration: 5\nchecks: [{kind: quiet, from: 4, duration: 2, max_std: 1}]\n",
               "past the scenario's end");
}

TEST(Scenario, EveryShippedScenarioFileIsValid) {
  int n = 0;
  for (const auto& f : std::filesystem::directory_iterator(RDIP_SOURCE_DIR "/scenarios")) {
    if (f.path().extension() != ".yaml") continue;
    auto s = load_scenario(f.path().string());
    EXPECT_TRUE(s) << s.message();
    if (s) {
      EXPECT_FALSE(s->checks.empty()) << f.path();
    }
    ++n;
  }
  EXPECT_GE(n, 5);
}

}  // namespace
}  // namespace rdip::scenario
