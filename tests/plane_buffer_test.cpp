// The replay buffer and the learner against the test as their other side (issue 4), with the
// real binaries: a buffer counts and never stores malformed, non-finite and out-of-range
// transitions, refuses an oversize sample request and restores its snapshot; a prioritized buffer
// applies only current priority updates; a learner given batches that do not fit it names both
// sizes and keeps its checkpoint. Domains 21 and 24.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <thread>

#include "bus/bus.h"
#include "bus/plane.h"
#include "fastdds/trainPubSubTypes.h"
#include "plane_batch.h"
#include "plane_child.h"
#include "test_util/run_command.h"

namespace rdip {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using test::Child;
using test::eventually;
using test::fresh_dir;
using test::read_file;
using test::run_command;

idl::TransitionBatch good_batch(int n) { return test::transition_batch(n, "plane_e2e"); }

// The buffer as workers and a learner see it: one participant with the transitions and
// sample-request writers, the sample and stats readers, and with `prioritized` the
// priority-update writer; connect() waits until the buffer has matched them.
struct BufferClient {
  bus::Participant p;
  bus::Writer<idl::TransitionBatch> tw;
  bus::Writer<idl::SampleRequest> rq;
  bus::Reader<idl::SampleBatch> sb;
  bus::Reader<idl::BufferStats> sr;
  std::optional<bus::Writer<idl::PriorityUpdate>> pw;
  idl::BufferStats last;

  static Result<BufferClient> connect(int domain, const std::string& name, bool prioritized) {
    bus::BusOptions o;
    o.domain_id = domain;
    o.name = name;
    auto p = bus::Participant::create(o);
    if (!p) return Error{p.message()};
    namespace pl = bus::plane;
    auto tw = p->writer<idl::TransitionBatch, idl::TransitionBatchPubSubType>(pl::kTransitions, pl::kTransitionsWriter);
    auto rq = p->writer<idl::SampleRequest, idl::SampleRequestPubSubType>(pl::kSampleRequest, pl::kSampleRequestWriter);
    auto sb = p->reader<idl::SampleBatch, idl::SampleBatchPubSubType>(pl::kSampleBatch, pl::kSampleBatchReader);
    auto sr = p->reader<idl::BufferStats, idl::BufferStatsPubSubType>(pl::kBufferStats, pl::kStatsReader);
    if (!tw || !rq || !sb || !sr) return Error{"cannot create the client's endpoints"};
    std::optional<bus::Writer<idl::PriorityUpdate>> pw;
    if (prioritized) {
      auto w = p->writer<idl::PriorityUpdate, idl::PriorityUpdatePubSubType>(pl::kPriorityUpdate, pl::kPriorityUpdateWriter);
      if (!w) return Error{w.message()};
      pw.emplace(std::move(*w));
    }
    BufferClient c{std::move(*p), std::move(*tw), std::move(*rq), std::move(*sb), std::move(*sr), std::move(pw), {}};
    if (!eventually([&] {
          return c.tw.matched() == 1 && c.rq.matched() == 1 && c.sb.matched() == 1 && (!c.pw || c.pw->matched() == 1);
        }, 20s))
      return Error{"the buffer did not match the client within 20 s"};
    return c;
  }

  // Until the latest BufferStats satisfies ok (kept in `last`).
  bool wait_for(const std::function<bool(const idl::BufferStats&)>& ok, std::chrono::seconds limit) {
    return eventually([&] {
      for (idl::BufferStats s; sr.take(s);) last = s;
      return ok(last);
    }, limit);
  }
};

// A buffer whose batches do not fit the learner (one-hot observations, 13, for a learner of the
// scalar EP, 10): the learner stops with both sizes and the flag to change named, and keeps the
// run's checkpoint rather than losing its updates.
TEST(PlaneE2E, ALearnerGivenMisfitBatchesNamesTheSizesAndCheckpoints) {
  constexpr int kDomain = 24;
  const std::string dir = fresh_dir("misfit");
  fs::create_directories(dir);
  Child buffer({RDIP_BUFFER, "--domain", std::to_string(kDomain), "--capacity", "1000", "--obs-size", "13",
                "--min-size", "1", "--stats-every", "0.2"},
               dir + "/buffer.out");
  auto client = BufferClient::connect(kDomain, "plane_e2e_misfit", false);
  ASSERT_TRUE(client.ok()) << client.message() << "\n" << buffer.output();
  idl::TransitionBatch b = good_batch(64);
  b.obs_size(13);
  b.obs(std::vector<float>(64 * 13, 0.5f));
  b.next_obs(std::vector<float>(64 * 13, 0.25f));
  ASSERT_TRUE(client->tw.write(b).ok());
  ASSERT_TRUE(client->wait_for([](const idl::BufferStats& s) { return s.inserted() == 64; }, 20s));
  Child learner({RDIP_LEARNER, "--domain", std::to_string(kDomain), "--run-dir", dir + "/run", "--batch", "32",
                 "--actor-hidden", "32,32", "--critic-hidden", "32,32"},
                dir + "/learner.out");
  const int status = learner.wait(60s);
  const std::string out = learner.output();
  EXPECT_NE(status, 0) << out;
  EXPECT_NE(out.find("a SampleBatch of 32 transitions of obs_size 13 and act_size 1 does not match this learner's --batch "
                     "32, observation size 10 (--ep-encoding)"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("(checkpointed at 0 updates)"), std::string::npos) << out;
  EXPECT_TRUE(fs::exists(dir + "/run/agent.ckpt"));

  // The run's options are saved beside the checkpoint: a resume with another value is refused,
  // naming it; the same values (another spelling, a default given) resume, and meet the misfit.
  const std::string args = read_file(dir + "/run/learner.args");
  EXPECT_NE(args.find("--batch 32\n"), std::string::npos) << args;
  EXPECT_NE(args.find("--lr 0.0003  (default)\n"), std::string::npos) << args;
  const std::vector<std::string> same = {RDIP_LEARNER, "--domain", std::to_string(kDomain), "--run-dir", dir + "/run",
                                         "--resume", "--actor-hidden", "32,32", "--critic-hidden", "32,32"};
  std::vector<std::string> other = same;
  other.insert(other.end(), {"--batch", "64"});
  const auto refused = run_command(other);
  EXPECT_EQ(refused.exit_code, 2) << refused.err;
  EXPECT_NE(refused.err.find("have '--batch 32', given '--batch 64': give the run's options (only --total-steps"),
            std::string::npos)
      << refused.err;
  std::vector<std::string> again = same;
  again.insert(again.end(), {"--batch", "32", "--lr", "3e-4", "--publish-every", "7"});
  Child resumed(again, dir + "/resumed.out");
  EXPECT_EQ(resumed.wait(60s), 3) << resumed.output();
  EXPECT_NE(resumed.output().find("does not match this learner's --batch 32"), std::string::npos) << resumed.output();
}

TEST(PlaneE2E, BufferRejectsBadTransitionsRefusesOversizeSamplesAndRestoresItsSnapshot) {
  constexpr int kDomain = 21;
  const std::string dir = fresh_dir("buffer");
  fs::create_directories(dir);
  const std::string snap = dir + "/buffer.snapshot";
  const std::vector<std::string> argv = {RDIP_BUFFER, "--domain", std::to_string(kDomain), "--capacity", "1000",
                                         "--min-size", "1", "--snapshot", snap, "--stats-every", "0.2"};
  auto buffer = std::make_unique<Child>(argv, dir + "/buffer1.out");
  auto client = BufferClient::connect(kDomain, "plane_e2e_client", false);
  ASSERT_TRUE(client.ok()) << client.message() << "\n" << buffer->output();
  BufferClient& stats = *client;
  auto* tw = &client->tw;
  auto* rq = &client->rq;
  auto* sb = &client->sb;

  auto b = good_batch(8);
  b.obs()[0] = NAN;                // transition 0: non-finite
  b.reward()[1] = INFINITY;        // transition 1: non-finite
  b.act()[2] = 2.0f;               // transition 2: action outside [-1, 1]
  b.next_obs()[3 * 10 + 4] = 1e9f; // transition 3: observation out of range
  ASSERT_TRUE(tw->write(b).ok());
  auto malformed = good_batch(5);
  malformed.obs_size(12);          // wrong observation size: all 5 refused
  ASSERT_TRUE(tw->write(malformed).ok());

  EXPECT_TRUE(stats.wait_for([](const idl::BufferStats& s) { return s.inserted() == 4 && s.rejected_range() == 7; }, 20s))
      << "inserted " << stats.last.inserted() << " range " << stats.last.rejected_range();
  EXPECT_EQ(stats.last.rejected_nonfinite(), 2u);
  EXPECT_EQ(stats.last.size(), 4u);
  // The misfit batch is said on stderr once, with both sizes.
  EXPECT_NE(buffer->output().find("batches of worker 'plane_e2e' (obs_size 12, act_size 1) do not fit this buffer's "
                                  "--obs-size 10 and --act-size 1"),
            std::string::npos)
      << buffer->output();

  // A sample over the SampleBatch bound is refused with the reason; a fitting one is served.
  idl::SampleRequest q;
  q.learner("plane_e2e");
  q.seq(1);
  q.batch_size(5000);
  q.credits(1);
  q.reset(true);
  ASSERT_TRUE(rq->write(q).ok());
  idl::SampleBatch got;
  ASSERT_TRUE(eventually([&] { return sb->take(got); }, 10s));
  EXPECT_EQ(got.status(), idl::SAMPLE_REFUSED);
  EXPECT_NE(got.reason().to_string().find("5000"), std::string::npos) << got.reason().to_string();
  q.seq(2);
  q.batch_size(3);
  ASSERT_TRUE(rq->write(q).ok());
  ASSERT_TRUE(eventually([&] { return sb->take(got); }, 10s));
  EXPECT_EQ(got.status(), idl::SAMPLE_OK);
  EXPECT_EQ(got.size(), 3u);
  ASSERT_EQ(got.obs().size(), 30u);
  for (float v : got.obs()) EXPECT_EQ(v, 0.5f);  // only the good transitions were stored
  for (float v : got.act()) EXPECT_EQ(v, 0.5f);

  // SIGTERM writes the snapshot; a new buffer on the same file has the same contents.
  buffer->signal(SIGTERM);
  ASSERT_EQ(buffer->wait(30s), 0) << buffer->output();
  EXPECT_NE(buffer->output().find("4 stored, 4 inserted, 2 rejected (non-finite), 7 rejected (range)"), std::string::npos)
      << buffer->output();
  buffer = std::make_unique<Child>(argv, dir + "/buffer2.out");
  EXPECT_TRUE(eventually([&] { return buffer->output().find("restored 4 transitions") != std::string::npos; }, 20s))
      << buffer->output();
  EXPECT_TRUE(stats.wait_for([](const idl::BufferStats& s) { return s.size() == 4 && s.stamp_ns() > 0 && s.rejected_range() == 7; }, 20s));
  buffer->signal(SIGTERM);
  EXPECT_EQ(buffer->wait(30s), 0) << buffer->output();
}

// A prioritized buffer as a learner sees it: batches carry transition ids and weights; a priority
// update is applied, except one of another buffer epoch, the ids overwritten since (stale), and one
// with a non-finite TD error (refused whole).
TEST(PlaneE2E, PrioritizedBufferAppliesOnlyCurrentPriorityUpdates) {
  constexpr int kDomain = 21;
  const std::string dir = fresh_dir("prioritized_buffer");
  fs::create_directories(dir);
  Child buffer({RDIP_BUFFER, "--domain", std::to_string(kDomain), "--name", "per_buffer", "--capacity", "10",
                "--min-size", "1", "--stats-every", "0.2", "--prioritized"},
               dir + "/buffer.out");
  auto client = BufferClient::connect(kDomain, "plane_e2e_per_client", true);
  ASSERT_TRUE(client.ok()) << client.message() << "\n" << buffer.output();
  BufferClient& stats = *client;
  auto* tw = &client->tw;
  auto* rq = &client->rq;
  auto* sb = &client->sb;
  auto* pw = &*client->pw;
  ASSERT_TRUE(tw->write(good_batch(8)).ok());  // ids 0..7
  ASSERT_TRUE(stats.wait_for([](const idl::BufferStats& s) { return s.inserted() == 8; }, 20s));
  EXPECT_TRUE(stats.last.prioritized());

  idl::SampleRequest q;
  q.learner("plane_e2e_per");
  q.seq(1);
  q.batch_size(4);
  q.credits(1);
  q.reset(true);
  ASSERT_TRUE(rq->write(q).ok());
  idl::SampleBatch got;
  ASSERT_TRUE(eventually([&] { return sb->take(got); }, 10s));
  ASSERT_EQ(got.status(), idl::SAMPLE_OK);
  ASSERT_EQ(got.ids().size(), 4u);
  ASSERT_EQ(got.weights().size(), 4u);
  EXPECT_NE(got.epoch(), 0u);
  for (std::size_t j = 0; j < 4; ++j) {
    EXPECT_LT(got.ids()[j], 8u);
    EXPECT_EQ(got.weights()[j], 1.0f);  // every priority is still the initial one
  }
  auto update = [&](std::uint64_t epoch, std::vector<std::uint64_t> ids, float td) {
    idl::PriorityUpdate u;
    u.learner("plane_e2e_per");
    u.epoch(epoch);
    u.td_errors(std::vector<float>(ids.size(), td));
    u.ids(std::move(ids));
    return pw->write(u).ok();
  };
  ASSERT_TRUE(update(got.epoch(), got.ids(), 0.5f));      // applied: 4
  ASSERT_TRUE(update(got.epoch() + 1, got.ids(), 0.5f));  // another epoch: 4 stale
  ASSERT_TRUE(update(got.epoch(), got.ids(), NAN));       // refused
  EXPECT_TRUE(stats.wait_for([](const idl::BufferStats& s) {
    return s.priorities_applied() == 4 && s.priorities_stale() == 4 && s.priority_updates_refused() == 1;
  }, 20s)) << stats.last.priorities_applied() << " " << stats.last.priorities_stale();
  ASSERT_TRUE(tw->write(good_batch(8)).ok());  // ids 8..15: 0..5 overwritten (capacity 10)
  ASSERT_TRUE(stats.wait_for([](const idl::BufferStats& s) { return s.inserted() == 16; }, 20s));
  ASSERT_TRUE(update(got.epoch(), {0, 1, 9}, 2.0f));  // 9 applied, 0 and 1 stale
  EXPECT_TRUE(stats.wait_for([](const idl::BufferStats& s) { return s.priorities_applied() == 5 && s.priorities_stale() == 6; },
                             20s)) << stats.last.priorities_applied() << " " << stats.last.priorities_stale();
  buffer.signal(SIGTERM);
  ASSERT_EQ(buffer.wait(30s), 0) << buffer.output();
  EXPECT_NE(buffer.output().find("priorities: 5 applied, 6 stale, 1 updates refused"), std::string::npos) << buffer.output();
}

}  // namespace
}  // namespace rdip
