// DDS-Security on the training plane (issue 24, item 2) with the real binaries: `rdip train
// --workers --security DIR` trains with every service authenticated and its topics encrypted;
// an unauthenticated participant, and one certified by another CA (a forged folder made by
// `rdip security init` too), read no transitions and get no transitions or policy into the
// plane; an authenticated identity is refused the endpoints its permissions do not give; bad
// security files are named in one line, exit 2, nothing started. The participant that tries is
// tests/plane_intruder.cpp; each refusal has a control in which the permitted identity does
// the same and succeeds, so that every check can fail. Domains 170-174.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <thread>

#include "rt_process.h"
#include "test_util/run_command.h"

namespace rdip {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using test::Process;
using test::run_command;
using test::split_lines;

const std::string& tmp() {
  static const std::string d = [] {
    const std::string p = (fs::temp_directory_path() / ("rdip_plane_security." + std::to_string(::getpid()))).string();
    fs::remove_all(p);
    fs::create_directories(p);
    std::atexit([] { fs::remove_all(tmp()); });
    return p;
  }();
  return d;
}

// The plane's folder and a forged one (its own CA, the same role names): each made once.
const std::string& folder(const std::string& name) {
  static std::map<std::string, std::string> made;
  if (auto it = made.find(name); it != made.end()) return it->second;
  const std::string dir = tmp() + "/" + name;
  const auto r = run_command({RDIP_BIN, "security", "init", dir, "--roles", "training"});
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  return made[name] = dir;
}
const std::string& secured() { return folder("security"); }
const std::string& forged() { return folder("forged"); }

std::vector<std::string> as(const std::string& dir, const std::string& role) {
  return {"--security", dir, "--identity", role};
}

// plane_intruder for `seconds` doing `what`, with `security` ({} for none).
test::CommandResult intrude(int domain, const std::string& what, const std::vector<std::string>& security, double seconds = 3) {
  std::vector<std::string> argv = {RDIP_PLANE_INTRUDER, "--domain", std::to_string(domain), what, "--seconds",
                                   std::to_string(seconds)};
  if (seconds > 10) argv.push_back("--until-read");  // a control: up to `seconds` for the handshake
  argv.insert(argv.end(), security.begin(), security.end());
  return run_command(argv);
}

// "matched M samples N" -> {M, N}; {-1, -1} when the line is not there.
std::pair<long, long> counts(const std::string& out) {
  long m = -1, n = -1;
  if (const auto at = out.find("matched "); at != std::string::npos) std::sscanf(out.c_str() + at, "matched %ld samples %ld", &m, &n);
  return {m, n};
}

// The first number after `key` in `text`, or -1.
long number_after(const std::string& text, const std::string& key) {
  const auto at = text.rfind(key);
  return at == std::string::npos ? -1 : std::atol(text.c_str() + at + key.size());
}

TEST(PlaneSecurity, ASecuredPlaneTrainsAndOutsidersReadNothing) {
  const std::string run = tmp() + "/run", d = "170";
  Process plane({RDIP_BIN, "train", "--workers", "1", "--run-dir", run, "--domain", d, "--security", secured(), "--steps",
                 "1000000", "--envs", "4", "--learning-starts", "300", "--batch", "32", "--actor-hidden", "16,16",
                 "--critic-hidden", "16,16", "--buffer", "20000", "--episode-steps", "100", "--publish-every", "20",
                 "--progress-every", "0.5", "--checkpoint-every", "1"});
  // The permitted monitor sees the learner, the buffer and the worker.
  auto seen = run_command({RDIP_BIN, "monitor", "--once", "--wait", "60", "--domain", d, "--security", secured()});
  ASSERT_EQ(seen.exit_code, 0) << seen.out << seen.err << plane.out() << plane.err();
  EXPECT_NE(seen.out.find("learner learner"), std::string::npos) << seen.out;
  EXPECT_NE(seen.out.find("worker sim_worker/0"), std::string::npos) << seen.out;
  // An unauthenticated monitor hears nothing.
  auto blind = run_command({RDIP_BIN, "monitor", "--once", "--wait", "3", "--domain", d});
  EXPECT_EQ(blind.exit_code, 3) << blind.out << blind.err;
  EXPECT_NE(blind.err.find("nothing heard"), std::string::npos) << blind.err;

  // Transitions: nothing for the unauthenticated or the forged buffer; the permitted buffer
  // identity reads them (the control).
  for (const auto& who : {std::vector<std::string>{}, as(forged(), "buffer")}) {
    const auto r = intrude(170, "--read-transitions", who);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(counts(r.out), std::make_pair(0L, 0L)) << (who.empty() ? "unauthenticated" : "forged") << ": " << r.out;
  }
  const auto control = intrude(170, "--read-transitions", as(secured(), "buffer"), 20);
  EXPECT_EQ(control.exit_code, 0) << control.err;
  EXPECT_GE(counts(control.out).first, 1) << control.out;
  EXPECT_GT(counts(control.out).second, 0) << control.out;
  // The monitor and the worker identities may not read transitions; the monitor reads metrics.
  for (const char* role : {"monitor", "worker"}) {
    const auto r = intrude(170, "--read-transitions", as(secured(), role), 0.5);
    EXPECT_EQ(r.exit_code, 4) << role << ": " << r.out << r.err;
    EXPECT_NE(r.err.find("not allowed by the permissions of identity " + std::string(role)), std::string::npos) << r.err;
  }
  const auto metrics = intrude(170, "--read-metrics", as(secured(), "monitor"), 20);
  EXPECT_GT(counts(metrics.out).second, 0) << metrics.out << metrics.err;

  // The plane trained: the learner made updates and published policy versions.
  EXPECT_EQ(plane.stop(120), 0) << plane.out() << plane.err();
  const std::string log = test::read_file(run + "/logs/learner.log");
  EXPECT_GT(number_after(log, "learner: stopped: "), 0) << log;
  EXPECT_GT(number_after(log, "policy version "), 0) << log;
  EXPECT_NE(plane.out().find("DDS-Security from " + secured()), std::string::npos) << plane.out();
}

TEST(PlaneSecurity, OutsidersGetNoTransitionsIntoTheBuffer) {
  // Unauthenticated and forged workers write transitions for 3 s each; the monitor identity may
  // not write them at all: the buffer inserts none.
  {
    Process buffer({RDIP_BUFFER, "--domain", "171", "--security", secured(), "--identity", "buffer"});
    std::this_thread::sleep_for(500ms);
    for (const auto& who : {std::vector<std::string>{}, as(forged(), "worker")}) {
      const auto r = intrude(171, "--write-transitions", who);
      EXPECT_EQ(r.exit_code, 0) << r.err;
      EXPECT_EQ(counts(r.out).first, 0) << (who.empty() ? "unauthenticated" : "forged") << ": " << r.out;
      EXPECT_GT(counts(r.out).second, 0) << r.out;
    }
    const auto r = intrude(171, "--write-transitions", as(secured(), "monitor"), 0.5);
    EXPECT_EQ(r.exit_code, 4) << r.out << r.err;
    EXPECT_NE(r.err.find("cannot create a writer on 'rdip/train/transitions'"), std::string::npos) << r.err;
    EXPECT_EQ(buffer.stop(), 0) << buffer.err();
    EXPECT_EQ(number_after(buffer.out(), "stored, "), 0) << buffer.out();
  }
  // The control: the permitted worker identity's transitions are inserted.
  Process buffer({RDIP_BUFFER, "--domain", "172", "--security", secured(), "--identity", "buffer"});
  std::this_thread::sleep_for(500ms);
  const auto r = intrude(172, "--write-transitions", as(secured(), "worker"));
  EXPECT_GE(counts(r.out).first, 1) << r.out << r.err;
  EXPECT_EQ(buffer.stop(), 0) << buffer.err();
  EXPECT_GT(number_after(buffer.out(), "stored, "), 0) << buffer.out();
}

TEST(PlaneSecurity, OutsidersGetNoPolicyIntoAWorker) {
  // A worker receives policy versions; one that does not fit its actor is reported on stderr
  // ("policy version 77 does not fit") at the end of an episode, which shows that it reached it. It steps only with a buffer to send to.
  Process buffer({RDIP_BUFFER, "--domain", "173", "--security", secured(), "--identity", "buffer"});
  Process worker({RDIP_WORKER, "--domain", "173", "--security", secured(), "--envs", "2", "--actor-hidden", "16,16",
                  "--episode-steps", "20", "--ack-wait", "0"});
  std::this_thread::sleep_for(500ms);
  for (const auto& who : {std::vector<std::string>{}, as(forged(), "learner")}) {
    const auto r = intrude(173, "--write-policy", who);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(counts(r.out).first, 0) << (who.empty() ? "unauthenticated" : "forged") << ": " << r.out;
  }
  const auto refused = intrude(173, "--write-policy", as(secured(), "worker"), 0.5);
  EXPECT_EQ(refused.exit_code, 4) << refused.out << refused.err;
  EXPECT_NE(refused.err.find("not allowed by the permissions of identity worker"), std::string::npos) << refused.err;
  EXPECT_EQ(worker.err().find("policy version 77"), std::string::npos) << worker.err();
  // The control: the learner identity's version 78 arrives (and 77 never did, though the worker
  // looked for a new version at every episode's end, every 20 steps, all along).
  auto control = as(secured(), "learner");
  control.insert(control.end(), {"--version", "78"});
  const auto r = intrude(173, "--write-policy", control);
  EXPECT_GE(counts(r.out).first, 1) << r.out << r.err;
  EXPECT_EQ(worker.stop(), 0);
  EXPECT_EQ(buffer.stop(), 0);
  EXPECT_NE(worker.err().find("policy version 78 does not fit"), std::string::npos) << worker.err();
  EXPECT_EQ(worker.err().find("policy version 77"), std::string::npos) << worker.err();
}

// One line naming the file, exit 2, nothing made.
void expect_refused(const test::CommandResult& r, const std::string& names) {
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_EQ(split_lines(r.err).size(), 1u) << r.err;
  EXPECT_NE(r.err.find(names), std::string::npos) << r.err;
}

TEST(PlaneSecurity, BadSecurityFilesAreNamedAndNothingStarts) {
  const std::string bad = tmp() + "/bad";
  fs::remove_all(bad);
  fs::copy(secured(), bad, fs::copy_options::recursive);
  std::ofstream(bad + "/worker/cert.pem") << "not a certificate\n";
  fs::copy_file(forged() + "/learner/permissions.p7s", bad + "/learner/permissions.p7s", fs::copy_options::overwrite_existing);
  fs::copy_file(bad + "/buffer/key.pem", bad + "/monitor/key.pem", fs::copy_options::overwrite_existing);
  const std::string d = "174";
  expect_refused(run_command({RDIP_WORKER, "--domain", d, "--security", bad}), "security file " + bad + "/worker/cert.pem:");
  const std::string run = tmp() + "/bad_run";
  expect_refused(run_command({RDIP_LEARNER, "--domain", d, "--run-dir", run, "--security", bad}),
                 "security file " + bad + "/learner/permissions.p7s: its signature does not verify");
  EXPECT_FALSE(fs::exists(run));
  expect_refused(run_command({RDIP_BUFFER, "--domain", d, "--security", bad, "--identity", "nobody"}),
                 "security file " + bad + "/nobody/cert.pem: missing");
  expect_refused(run_command({RDIP_BIN, "monitor", "--once", "--domain", d, "--security", bad}),
                 "security file " + bad + "/monitor/key.pem:");
  // The launcher checks every role before it starts any: nothing in the run directory.
  const auto t = run_command({RDIP_BIN, "train", "--workers", "1", "--run-dir", run, "--domain", d, "--security", bad});
  expect_refused(t, bad + "/learner/permissions.p7s");
  EXPECT_NE(t.err.find(bad + "/worker/cert.pem"), std::string::npos) << t.err;
  EXPECT_FALSE(fs::exists(run + "/logs"));
  // The options themselves.
  expect_refused(run_command({RDIP_WORKER, "--domain", d, "--security", tmp() + "/none"}), tmp() + "/none");
  expect_refused(run_command({RDIP_BUFFER, "--domain", d, "--identity", "buffer"}), "--identity requires --security");
  // Fast DDS 2.9's discovery server passes no secured participant (docs/security.md): refused.
  for (const std::vector<std::string>& argv :
       {std::vector<std::string>{RDIP_BUFFER, "--domain", d}, {RDIP_BIN, "train", "--workers", "1", "--run-dir", run, "--domain", d}}) {
    auto a = argv;
    a.insert(a.end(), {"--security", secured(), "--discovery-server", "127.0.0.1:11811"});
    expect_refused(run_command(a), "DDS-Security and a discovery server do not go together");
  }
  EXPECT_FALSE(fs::exists(run + "/logs"));
  // The control: the plane's own folder is accepted by the same check.
  const auto ok = run_command({RDIP_BIN, "security", "check", secured()});
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
}

}  // namespace
}  // namespace rdip
