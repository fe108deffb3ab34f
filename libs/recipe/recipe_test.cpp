#include "recipe/recipe.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "model/params.h"
#include "recipe/plan.h"
#include "recipe/spread.h"
#include "test_util/run_command.h"

namespace rdip::recipe {
namespace {

namespace fs = std::filesystem;

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// A recipe small enough for a test: every stage, a few candidates each.
RecipeOptions tiny(const std::string& dir) {
  RecipeOptions o;
  o.out_dir = dir;
  o.seed = 3;
  o.budget_s = 3600;
  o.bar.trials = 1;
  o.bar.reward_episodes = 8;
  o.tqc.steps = 4000;
  o.tqc.candidate_every = 2000;
  o.tqc.envs = 4;
  o.tqc.learning_starts = 1000;
  o.tqc.buffer = 10'000;
  o.dagger.rounds = 3;
  o.dagger.fast_rounds = 2;
  o.dagger.robust_from = 2;
  o.dagger.labels = 1000;
  o.dagger.episode_steps = 100;
  o.planner.rounds = 2;
  o.planner.labels = 400;
  o.planner.episode_steps = 100;
  o.planner.samples = 8;
  o.planner.horizon = 10;
  o.es.iterations = 4;
  o.es.spread_iterations = 2;
  o.es.pairs = 2;
  o.es.episodes = 4;
  o.es.episode_steps = 100;
  o.es.validate_every = 2;
  o.es.validate_episodes = 8;
  return o;
}

std::string fresh_dir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("rdip_recipe_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  return p.string();
}

// candidates.csv without the wall-time column (the one thing two runs differ in).
std::string candidates_without_time(const std::string& dir) {
  return test::without_column(slurp(dir + "/candidates.csv"), 3);
}

TEST(RecipeState, ReadsBackWhatItWrites) {
  RecipeState s;
  s.stage = Stage::kEs;
  s.elapsed_s = 1234.5678901234;
  s.teacher = "tqc/candidate-00000200000.rdpol";
  s.dagger_rounds = 7;
  s.planner_rounds = 2;
  s.es_part = 1;
  s.budget_spent = true;
  auto back = RecipeState::parse(s.text(), "x");
  ASSERT_TRUE(back) << back.message();
  EXPECT_EQ(back->text(), s.text());
  // A state from before the stages' times were kept: its time is its stage's.
  auto old = RecipeState::parse("stage tqc\nelapsed_s 100\nstopped_by \n", "x");
  ASSERT_TRUE(old) << old.message();
  EXPECT_EQ(old->stage_s[0], 100);
  // A state from before the planner stage: its stage by name, no planner rounds or time.
  auto before = RecipeState::parse("stage es\nelapsed_s 9\ndagger_rounds 14\nes_part 1\nseconds_tqc 5\nseconds_dagger 3\n"
                                   "seconds_es 1\nseconds_report 0\n", "x");
  ASSERT_TRUE(before) << before.message();
  EXPECT_EQ(before->stage, Stage::kEs);
  EXPECT_EQ(before->planner_rounds, 0);
  EXPECT_EQ(before->stage_s[static_cast<std::size_t>(Stage::kPlanner)], 0);
  EXPECT_EQ(before->stage_s[static_cast<std::size_t>(Stage::kEs)], 1);
  auto bad = RecipeState::parse("stage dagger\nrounds 3\n", "run/recipe.state");
  ASSERT_FALSE(bad);
  EXPECT_NE(bad.message().find("run/recipe.state: rounds: unknown key"), std::string::npos) << bad.message();
  EXPECT_FALSE(RecipeState::parse("stage warmup\n", "x"));
  EXPECT_FALSE(RecipeState::parse("elapsed_s 1\n", "x"));  // no stage
}

TEST(RecipeState, CandidatesReadBackAndTheBestIsByTheBar) {
  Candidate a{"tqc", 200000, "tqc/a.rdpol", 10, {0.0, 1.0, 0.9, 600, 800}};
  Candidate b{"dagger", 3, "dagger/b.rdpol", 20, {0.95, 1.0, 0.85, 815, 812}};
  Candidate c{"es", 0, "es/c.rdpol", 30, {1.0, 1.0, 0.85, 838, 836}};
  auto back = parse_candidates(candidates_csv({a, b, c}), "t.csv");
  ASSERT_TRUE(back) << back.message();
  ASSERT_EQ(back->size(), 3u);
  EXPECT_EQ((*back)[1].file, "dagger/b.rdpol");
  EXPECT_EQ((*back)[2].score.alone_reward, 838);
  const Bar bar;
  EXPECT_EQ(best_candidate(*back, bar)->file, "es/c.rdpol");
  EXPECT_EQ(best_candidate(*back, bar, "tqc")->file, "tqc/a.rdpol");
  EXPECT_TRUE(c.score.meets(bar));
  EXPECT_FALSE(b.score.meets(bar));  // 815 < 820
  EXPECT_NEAR(b.score.shortfall(bar), 0.05, 1e-12);
  EXPECT_FALSE(parse_candidates("stage,id\n", "t.csv"));
  auto row = parse_candidates(candidates_csv({a}) + "es,1,f,x,1,1,1,1,1\n", "t.csv");
  ASSERT_FALSE(row);
  EXPECT_NE(row.message().find("row 3"), std::string::npos) << row.message();
}

// The spread from rdip identify's report: 3 standard errors where determined (at least the
// base), 0.2 where not (identify writes its infinite error as null), the base where not fitted.
TEST(RecipeSpread, WiderWhereTheReportIsUnsure) {
  const std::string path = fresh_dir("spread") + ".json";
  std::ofstream(path) << R"({"parameters": [
    {"name": "M1", "start": 0.187, "fitted": 0.187, "moved_percent": 0},
    {"name": "Ixx1", "start": 1e-3, "fitted": 1.1e-3, "relative_std": 0.001, "determined": true},
    {"name": "Ixz1", "start": 1e-4, "fitted": 1.1e-4, "relative_std": 0.05, "determined": true},
    {"name": "Iyy1", "start": 4e-3, "fitted": 4.1e-3, "relative_std": 0.9, "determined": false},
    {"name": "Izz1", "start": 3e-3, "fitted": 3.1e-3, "relative_std": null, "determined": false}]})";
  auto s = spread_from_identify_report(path);
  ASSERT_TRUE(s) << s.message();
  auto at = [&](const char* name) {
    for (std::size_t k = 0; k < model::param_fields().size(); ++k)
      if (model::param_fields()[k].name == name) return (*s)[k];
    return -1.0;
  };
  EXPECT_DOUBLE_EQ(at("M1"), 0.1);
  EXPECT_DOUBLE_EQ(at("Ixx1"), 0.1);
  EXPECT_NEAR(at("Ixz1"), 0.15, 1e-12);
  EXPECT_DOUBLE_EQ(at("Iyy1"), 0.2);
  EXPECT_DOUBLE_EQ(at("Izz1"), 0.2);
  EXPECT_DOUBLE_EQ(at("L1"), 0.1);  // not in the report: held at its start
  EXPECT_DOUBLE_EQ(at("g"), 0.0);
  EXPECT_EQ(wider_than(*s, 0.1), "Iyy1 +-20 %, Izz1 +-20 %, Ixz1 +-15 %");  // Table 2 order
  for (const auto& [text, says] : std::vector<std::pair<std::string, std::string>>{
           {"not json", "not JSON"},
           {R"({"recordings": []})", "no \"parameters\" list"},
           {R"({"parameters": [{"start": 1}]})", "without a \"name\""},
           {R"({"parameters": [{"name": "M3"}]})", "unknown parameter \"M3\""},
           {R"({"parameters": [{"name": "M1", "relative_std": -1, "determined": true}]})", "M1: relative_std must be >= 0"}}) {
    std::ofstream(path) << text;
    auto bad = spread_from_identify_report(path);
    ASSERT_FALSE(bad) << text;
    EXPECT_NE(bad.message().find(says), std::string::npos) << bad.message();
    EXPECT_NE(bad.message().find(path), std::string::npos) << bad.message();
  }
  EXPECT_FALSE(spread_from_identify_report(path + ".missing"));
  fs::remove(path);
}

TEST(RecipePlan, TheTqcStageGetsWhatTheOthersLeave) {
  RecipeOptions o;
  o.budget_s = 7200;
  const double later = expected_seconds(Stage::kDagger, o) + expected_seconds(Stage::kPlanner, o) +
                       expected_seconds(Stage::kEs, o) + expected_seconds(Stage::kReport, o);
  EXPECT_GT(expected_seconds(Stage::kPlanner, o), 600);  // two rounds of 150 000 planner labels
  EXPECT_GT(later, 600);   // the default DAgger, planner and ES stages take minutes ...
  EXPECT_LT(later, 3600);  // ... not the budget
  EXPECT_DOUBLE_EQ(stage_deadline(Stage::kTqc, o), 7200 - later);
  EXPECT_DOUBLE_EQ(stage_deadline(Stage::kReport, o), 7200);
  o.budget_s = 600;  // less than the rest expects: TQC still gets a quarter
  EXPECT_DOUBLE_EQ(stage_deadline(Stage::kTqc, o), 150);
}

TEST(Recipe, RefusesBadOptionsAndADirectoryOfAnotherRun) {
  std::atomic<bool> stop{false};
  RecipeOptions o = tiny(fresh_dir("bad"));
  o.tqc.start_at_target = 0.8;
  o.es.pairs = 0;
  auto r = run(o, false, stop);
  ASSERT_FALSE(r);
  EXPECT_NE(r.message().find("tqc: start_at_equilibrium + start_at_target must be at most 1"), std::string::npos);
  EXPECT_NE(r.message().find("es: pairs must be in [1, 10000], got 0"), std::string::npos) << r.message();
  EXPECT_FALSE(fs::exists(o.out_dir));  // nothing written
  RecipeOptions fine = tiny(o.out_dir);
  auto resumed = run(fine, true, stop);
  ASSERT_FALSE(resumed);
  EXPECT_NE(resumed.message().find("holds no make-policy run"), std::string::npos) << resumed.message();
  // A run stopped at once, resumed on other parameters: refused (an edited parameter file).
  std::atomic<bool> stopped{true};
  ASSERT_TRUE(run(fine, false, stopped));
  RecipeOptions edited = fine;
  edited.params.L1 *= 1.01;
  auto other_plant = run(edited, true, stop);
  ASSERT_FALSE(other_plant);
  EXPECT_NE(other_plant.message().find("differ from the run's"), std::string::npos) << other_plant.message();
  fs::remove_all(o.out_dir);
  fs::create_directories(o.out_dir);
  std::ofstream(o.out_dir + "/notes.txt") << "mine\n";
  auto taken = run(fine, false, stop);
  ASSERT_FALSE(taken);
  EXPECT_NE(taken.message().find("is not empty"), std::string::npos) << taken.message();
  EXPECT_EQ(slurp(o.out_dir + "/notes.txt"), "mine\n");  // nothing lost
  fs::remove_all(o.out_dir);
}

// Every stage in order, and a run stopped inside the TQC stage and inside the DAgger stage
// resumes to the same candidates and the same policy, byte for byte.
TEST(Recipe, GoesThroughTheStagesAndAResumeIsTheUninterruptedRun) {
  std::atomic<bool> never{false};
  const std::string whole = fresh_dir("whole");
  std::vector<std::string> lines;
  auto r = run(tiny(whole), false, never, {}, [&](const std::string& l) { lines.push_back(l); });
  ASSERT_TRUE(r) << r.message();
  EXPECT_FALSE(r->stopped);
  std::string log;
  for (const auto& l : lines) log += l + "\n";
  const std::size_t tqc = log.find("stage tqc"), dagger = log.find("stage dagger"), planner = log.find("stage planner"),
                    es = log.find("stage es"), report = log.find("report: ");
  ASSERT_NE(report, std::string::npos) << log;
  EXPECT_TRUE(tqc < dagger && dagger < planner && planner < es && es < report) << log;
  EXPECT_NE(log.find("tqc candidate 2000"), std::string::npos) << log;
  EXPECT_NE(log.find("dagger candidate 2"), std::string::npos) << log;
  EXPECT_NE(log.find("planner candidate 1"), std::string::npos) << log;
  EXPECT_NE(log.find("es candidate 1"), std::string::npos) << log;
  for (const char* f : {"policy.rdpol", "policy.onnx", "candidates.csv", "recipe.state", "tqc/agent.ckpt",
                        "dagger/labels-02-2.bin", "planner/labels-01-1.bin", "planner/student-01.rdpol", "es/part-1.es"})
    EXPECT_TRUE(fs::exists(whole + "/" + f)) << f;
  EXPECT_EQ(r->report.alone.robustness.size(), 6u);
  EXPECT_NE(log.find("time: tqc "), std::string::npos) << log;  // each stage's share of the run
  EXPECT_NE(slurp(whole + "/recipe.state").find("seconds_dagger "), std::string::npos);
  EXPECT_NE(slurp(whole + "/recipe.state").find("seconds_planner "), std::string::npos);

  const std::string parts = fresh_dir("parts");
  std::atomic<bool> stop{false};
  int stops = 0;
  auto stop_inside = [&](const Progress& p) {
    // Inside the TQC stage (after its first candidate), inside DAgger's last round, inside the
    // planner's second round while it labels and inside the ES stage's first part, between two
    // validations.
    if ((stops == 0 && p.stage == Stage::kTqc && p.latest && p.latest->stage == "tqc") ||
        (stops == 1 && p.stage == Stage::kDagger && p.units == "round 3 of 3") ||
        (stops == 2 && p.stage == Stage::kPlanner && p.units == "round 2 of 2" && p.detail.rfind("labelling", 0) == 0) ||
        (stops == 3 && p.stage == Stage::kEs && p.units == "iteration 3 of 6"))
      stop = true;
  };
  // Four runs stopped where stop_inside says, then one to the end.
  Result<RunSummary> last = Error{"not run"};
  for (stops = 0; stops <= 4; ++stops) {
    stop = false;
    last = run(tiny(parts), stops > 0, stop, stop_inside);
    ASSERT_TRUE(last) << last.message();
    EXPECT_EQ(last->stopped, stops < 4) << stops;
  }
  EXPECT_EQ(candidates_without_time(parts), candidates_without_time(whole));
  EXPECT_EQ(slurp(parts + "/policy.rdpol"), slurp(whole + "/policy.rdpol"));
  EXPECT_EQ(last->best.file, r->best.file);
  EXPECT_EQ(slurp(parts + "/es/part-0.csv"), slurp(whole + "/es/part-0.csv"));
  EXPECT_EQ(slurp(parts + "/planner/student-01.rdpol"), slurp(whole + "/planner/student-01.rdpol"));
  fs::remove_all(whole);
  fs::remove_all(parts);
}

// Two learners: their candidates pooled, the stage ended at the first transition count where
// one met the teacher's bar (here trivially low: the first candidate), each learner run to it,
// whatever their speeds; twice the same run gives the same candidates and teacher.
TEST(Recipe, TwoLearnersEndAtTheFirstTeacherWhateverTheirSpeeds) {
  std::vector<std::string> runs;
  for (int r = 0; r < 2; ++r) {
    RecipeOptions o = tiny(fresh_dir("learners" + std::to_string(r)));
    o.tqc.learners = 2;
    o.tqc.teacher_cell = 0;
    o.tqc.teacher_reward = 0;
    o.dagger.rounds = 1;
    o.planner.rounds = 0;
    o.es.iterations = o.es.spread_iterations = 0;
    std::atomic<bool> never{false};
    std::string log;
    auto done = run(o, false, never, {}, [&](const std::string& l) { log += l + "\n"; });
    ASSERT_TRUE(done) << done.message();
    EXPECT_NE(log.find("tqc: done (a candidate met the teacher's bar)"), std::string::npos) << log;
    EXPECT_NE(log.find("tqc-1 candidate 2000"), std::string::npos) << log;
    EXPECT_EQ(log.find("candidate 4000"), std::string::npos) << log;  // neither ran past the teacher's step
    const std::string state = slurp(o.out_dir + "/recipe.state");
    const std::size_t teacher = state.find("teacher ");
    runs.push_back(candidates_without_time(o.out_dir) + state.substr(teacher, state.find('\n', teacher) - teacher));
    fs::remove_all(o.out_dir);
  }
  EXPECT_EQ(runs[0], runs[1]);
}

}  // namespace
}  // namespace rdip::recipe
