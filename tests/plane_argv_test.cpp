// The launcher's argv for the learner (services/rdip/plane_argv.h) against the learner's own
// parser (services/learner/learner_options.h): every field the launch sets, given values other
// than the defaults, arrives as it was set, so the two cannot drift apart (issue 25: options
// defined once). No process starts.
#include <gtest/gtest.h>

#include <algorithm>

#include "bus/cli.h"
#include "cli/tqc_options_test_util.h"
#include "learner_options.h"
#include "plane_argv.h"

namespace rdip {
namespace {

learner::LearnerArgs parse_as_learner(const std::vector<std::string>& argv) {
  learner::LearnerArgs a;
  CLI::App app;
  learner::add_learner_options(app, a);
  std::vector<std::string> reversed(argv.rbegin(), argv.rend());  // CLI11 parses a reversed vector
  app.parse(reversed);
  EXPECT_EQ(learner::finish_learner_config(app, a), "");
  return a;
}

cli::PlaneLaunch changed_launch() {
  cli::PlaneLaunch l;
  l.run_dir = "/tmp/plane_argv_run";
  l.seed = 123456789012345ULL;
  l.env.ep_encoding = "onehot";
  l.env.rate_scale = 0.37;
  l.publish_every = 7;
  l.checkpoint_every = 12.5;
  l.steps = 98765;
  l.resume = true;
  l.candidate_every = 4321;
  l.update_threads = 3;
  l.tqc = cli::test::changed_tqc_options();
  return l;
}

void expect_arrives(const cli::PlaneLaunch& l) {
  const learner::LearnerArgs a = parse_as_learner(cli::learner_args(l));
  const learner::LearnerConfig& c = a.config;
  EXPECT_EQ(c.run_dir, l.run_dir);
  EXPECT_EQ(a.ep_encoding, l.env.ep_encoding);
  EXPECT_EQ(c.ep_one_hot, l.env.ep_encoding == "onehot");
  EXPECT_EQ(c.rate_scale, static_cast<float>(l.env.rate_scale));
  EXPECT_EQ(c.publish_every, l.publish_every);
  EXPECT_EQ(c.checkpoint_every_s, std::min(l.checkpoint_every, cli::kLearnerCheckpointMaxS));
  EXPECT_EQ(c.total_steps, l.steps);
  EXPECT_EQ(c.resume, l.resume);
  EXPECT_EQ(c.candidate_every, l.candidate_every);
  EXPECT_EQ(c.update_threads, l.update_threads);
  // Every TqcOptions field: the launch's, but obs_size and act_size (the learner's, from
  // --ep-encoding) and seed (the launch's own --seed).
  EXPECT_EQ(c.tqc.obs_size, l.env.ep_encoding == "onehot" ? 13 : 10);
  EXPECT_EQ(c.tqc.act_size, 1);
  EXPECT_EQ(c.tqc.seed, l.seed);
  cli::test::expect_same_tqc_options(c.tqc, l.tqc);
}

TEST(PlaneArgv, TheLearnerReadsWhatTheLauncherWrites) {
  cli::PlaneLaunch defaults;
  defaults.run_dir = "/tmp/plane_argv_run";
  expect_arrives(defaults);
  expect_arrives(changed_launch());
}

// learner.args of a run (what a resume compares) names the options the learner was given: the
// TQC options a launch changed are among them as given.
TEST(PlaneArgv, TheRunsOptionsNameWhatWasGiven) {
  const learner::LearnerArgs a = parse_as_learner(cli::learner_args(changed_launch()));
  auto find = [&](const std::string& name) {
    for (const RunOption& o : a.config.run_options)
      if (o.name == name) return o;
    return RunOption{"", "", false};
  };
  EXPECT_EQ(find("--actor-lr").value, "3.3e-05");
  EXPECT_TRUE(find("--actor-lr").given);
  EXPECT_EQ(find("--fixed-alpha").value, "true");
  EXPECT_EQ(find("--target-entropy").value, "-0.75");
  EXPECT_EQ(find("--lr").value, "0.00012345678");
  EXPECT_FALSE(find("--update-threads").given) << "the update's threads may change on a resume (the same bits)";
}

// The plane's transport (the bus options the launcher adds, bus_argv) may change on a resume:
// none of it is in learner.args.
TEST(PlaneArgv, TheBusOptionsAreNotTheRunsOptions) {
  cli::PlaneLaunch l = changed_launch();
  l.bus.domain_id = 42, l.bus.participant_profile = "rdip_participant_network", l.bus.peers = {"10.0.0.2"};
  l.bus.discovery_server = "10.0.0.1:11811";
  std::vector<std::string> argv = cli::learner_args(l);
  for (const std::string& f : bus::bus_argv(l.bus)) argv.push_back(f);
  const learner::LearnerArgs a = parse_as_learner(argv);
  EXPECT_EQ(a.config.bus.peers, l.bus.peers);
  for (const RunOption& o : a.config.run_options)
    for (const char* bus : {"--domain", "--participant-profile", "--peers", "--discovery-server"})
      EXPECT_NE(o.name, bus) << bus << " is in learner.args: a resume could not change it";
}

}  // namespace
}  // namespace rdip
