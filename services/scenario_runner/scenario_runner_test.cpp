// The scenario runner's report without its main() (scenario_runner.h, write_report).
#include "scenario_runner.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace rdip::scenario {
namespace {

std::string read(const std::filesystem::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

TEST(ScenarioRunnerService, DefaultsNeedAScenarioFile) {
  Config c;
  ASSERT_EQ(c.validate().size(), 1u);
  EXPECT_NE(c.validate()[0].find("--scenario"), std::string::npos);
  c.scenario = "x.yaml";
  EXPECT_TRUE(c.validate().empty());
  c.wait = 0;
  EXPECT_NE(join_problems(c.validate()).find("wait"), std::string::npos);
}

TEST(ScenarioRunnerService, WritesTheReportOfARunAndReplacesTheLastRunsFiles) {
  const auto dir = std::filesystem::temp_directory_path() / ("scenario_runner_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "plot.png") << "the last run's";
  Config c;
  c.out = dir.string();
  c.plot = false;
  Scenario s;
  s.name = "hold";
  s.duration = 1.5;
  RunSummary sum;
  sum.run.push_back({0.01, {0.1, 0.2, 0.3, 0, 0, 0}, 1.5, 2, 0});
  sum.results = {{"reach EP3", true, "in at 0.4 s"}, {"bridge stays ACTIVE", false, "no State recorded"}};
  sum.passed = false;
  ASSERT_TRUE(write_report(c, s, sum));
  EXPECT_FALSE(std::filesystem::exists(dir / "plot.png"));  // one run's files only
  const std::string csv = read(dir / "run.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "t,theta,alpha,beta,dtheta,dalpha,dbeta,u,lifecycle,flags");
  EXPECT_NE(csv.find("0.0100,0.100000,0.200000,0.300000,"), std::string::npos) << csv;
  const std::string json = read(dir / "report.json");
  EXPECT_NE(json.find("\"scenario\": \"hold\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"passed\": false"), std::string::npos) << json;
  EXPECT_NE(json.find("reach EP3"), std::string::npos) << json;
  std::filesystem::remove_all(dir);
}

TEST(ScenarioRunnerService, AReportThatCannotBeWrittenIsAnError) {
  Config c;
  c.out = "/nonexistent/scenario_runner_test";
  c.plot = false;
  const Status st = write_report(c, Scenario{}, RunSummary{});
  EXPECT_FALSE(st);
}

}  // namespace
}  // namespace rdip::scenario
