#include "ingest_log.h"

#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "fastdds/train.h"

namespace rdip::replay_buffer {
namespace {

namespace fs = std::filesystem;
constexpr int kObs = 3, kAct = 1;

idl::TransitionBatch batch(const std::string& worker, std::uint64_t epoch, std::uint64_t seq, int n, float tag) {
  idl::TransitionBatch b;
  b.worker(worker);
  b.epoch(epoch);
  b.seq(seq);
  b.obs_size(kObs);
  b.act_size(kAct);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < kObs; ++j) b.obs().push_back(tag + i), b.next_obs().push_back(-tag - i);
    b.act().push_back(0.5f);
    b.reward().push_back(tag * 10 + i);
    b.terminal().push_back(i % 2);
  }
  return b;
}

std::string fresh_base(const std::string& name) {
  const fs::path dir = fs::path(testing::TempDir()) / ("ingest_log_buffer_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return (dir / "buffer.snapshot").string();
}

// Until the log has synced everything; returns the workers acknowledged meanwhile.
std::vector<std::string> advance_all(IngestLog& log, std::uint64_t transitions) {
  std::vector<std::string> seen;
  for (int i = 0; i < 500 && log.acknowledged_transitions() < transitions; ++i) {
    for (auto& w : log.advance()) seen.push_back(w);
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return seen;
}

TEST(SourceTable, StoresEachBatchOfAWorkerProcessOnceAndInOrder) {
  SourceTable t;
  EXPECT_EQ(t.admit("w", 7, 0), Admit::kStore);
  EXPECT_EQ(t.admit("w", 7, 1), Admit::kAhead);  // batch 0 is missing
  t.stored("w", 7, 0, 5);
  EXPECT_EQ(t.admit("w", 7, 0), Admit::kResent);
  EXPECT_EQ(t.admit("w", 7, 1), Admit::kStore);
  EXPECT_EQ(t.admit("w", 7, 2), Admit::kAhead);
  // A new process of the same worker starts again at batch 0; its transitions add up.
  EXPECT_EQ(t.admit("w", 9, 0), Admit::kStore);
  EXPECT_EQ(t.admit("w", 9, 4), Admit::kAhead);
  t.stored("w", 9, 0, 3);
  EXPECT_EQ(t.find("w")->transitions, 8u);
  EXPECT_EQ(t.find("w")->batches, 1u);
  // Epoch 0: unsequenced, always stored.
  EXPECT_EQ(t.admit("tool", 0, 0), Admit::kStore);
  t.stored("tool", 0, 0, 2);
  EXPECT_EQ(t.admit("tool", 0, 0), Admit::kStore);
  BinaryWriter w;
  t.save(w);
  SourceTable back;
  BinaryReader r(w.bytes());
  ASSERT_TRUE(back.load(r).ok());
  EXPECT_EQ(back.find("w")->epoch, 9u);
  EXPECT_EQ(back.find("w")->transitions, 8u);
  EXPECT_EQ(back.find("tool")->transitions, 2u);
}

TEST(IngestLog, WithoutALogAcknowledgesAsSoonAsStored) {
  IngestLog log("", kObs, kAct);
  const auto b = batch("w", 3, 0, 4, 1);
  log.stored(b, std::vector<std::uint8_t>(4, 1), 4);
  EXPECT_EQ(log.acknowledged_transitions(), 0u);
  EXPECT_EQ(log.advance(), std::vector<std::string>{"w"});
  EXPECT_EQ(log.acknowledged_transitions(), 4u);
  EXPECT_FALSE(log.durable());
}

TEST(IngestLog, AcknowledgesOnlyWhatIsSyncedAndARestartRestoresItExactly) {
  const std::string base = fresh_base("restore");
  std::vector<float> first_rows;
  {
    IngestLog log(base, kObs, kAct);
    auto r = log.restore(0, 0, [](const LoggedBatch&) -> std::uint64_t { return 0; });
    ASSERT_TRUE(r.ok()) << r.message();
    EXPECT_EQ(r->batches, 0u);
    ASSERT_TRUE(log.durable());
    for (std::uint64_t s = 0; s < 5; ++s) {
      auto b = batch("a", 11, s, 4, static_cast<float>(s));
      std::vector<std::uint8_t> ok(4, 1);
      ok[1] = 0;  // one refused row is not logged
      log.stored(b, ok, 3);
    }
    log.stored(batch("b", 12, 0, 2, 9), {1, 1}, 2);
    EXPECT_EQ(log.acknowledged().find("a"), nullptr);  // nothing synced before advance()
    advance_all(log, 17);
    EXPECT_EQ(log.acknowledged_transitions(), 17u);
    EXPECT_EQ(log.acknowledged().find("a")->batches, 5u);
    EXPECT_EQ(log.acknowledged().find("b")->transitions, 2u);
    EXPECT_GT(log.log_bytes(), 0u);
  }
  IngestLog again(base, kObs, kAct);
  std::uint64_t rows = 0;
  auto r = again.restore(0, 0, [&](const LoggedBatch& b) -> std::uint64_t {
    EXPECT_EQ(b.obs_size, kObs);
    if (b.worker == "a" && b.seq == 0) {
      EXPECT_EQ(b.count, 3u);
      // Rows 0, 2, 3 of batch 0: obs, act, reward, next_obs, terminal.
      EXPECT_EQ(b.rows[0], 0.0f);
      EXPECT_EQ(b.rows[kObs], 0.5f);
      EXPECT_EQ(b.rows[kObs + 1], 0.0f);
      EXPECT_EQ(b.rows[kObs + 2], -0.0f);
      EXPECT_EQ(b.rows[2 * kObs + 2], 0.0f);
      const float* row2 = b.rows + (2 * kObs + kAct + 2);
      EXPECT_EQ(row2[0], 2.0f);
      EXPECT_EQ(row2[kObs + 1], 2.0f);       // reward of row 2: tag 0 * 10 + 2
      EXPECT_EQ(row2[2 * kObs + 2], 0.0f);  // terminal of row 2
    }
    rows += b.count;
    return b.count;
  });
  ASSERT_TRUE(r.ok()) << r.message();
  EXPECT_EQ(r->batches, 6u);
  EXPECT_EQ(r->transitions, 17u);
  EXPECT_EQ(rows, 17u);
  EXPECT_EQ(again.acknowledged_transitions(), 17u);
  EXPECT_EQ(again.acknowledged().find("a")->batches, 5u);
  // The batches restored are stored already when a worker sends them again.
  EXPECT_EQ(again.admit(batch("a", 11, 4, 1, 0)), Admit::kResent);
  EXPECT_EQ(again.admit(batch("a", 11, 5, 1, 0)), Admit::kStore);

  // A snapshot covers what came before: the segments before it go, and a restore from it replays
  // only what was logged after.
  auto first = again.begin_snapshot();
  ASSERT_TRUE(first.ok());
  BinaryWriter sources;
  again.save_sources(sources);
  again.end_snapshot(*first);
  EXPECT_EQ(replay::list_segments(base), (std::vector<std::uint64_t>{*first}));
  again.stored(batch("a", 11, 5, 2, 5), {1, 1}, 2);
  advance_all(again, 19);
  IngestLog third(base, kObs, kAct);
  BinaryReader in(sources.bytes());
  ASSERT_TRUE(third.load_sources(in).ok());
  auto r3 = third.restore(*first, 17, [](const LoggedBatch& b) -> std::uint64_t { return b.count; });
  ASSERT_TRUE(r3.ok()) << r3.message();
  EXPECT_EQ(r3->batches, 1u);
  EXPECT_EQ(third.acknowledged_transitions(), 19u);
  EXPECT_EQ(third.acknowledged().find("a")->batches, 6u);
  EXPECT_EQ(third.acknowledged().find("b")->batches, 1u);

  // A log of another layout is refused, naming both.
  IngestLog other(base, kObs + 1, kAct);
  auto bad = other.restore(0, 0, [](const LoggedBatch&) -> std::uint64_t { return 0; });
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("obs_size 3 and act_size 1, this one has 4 and 1"), std::string::npos) << bad.message();
}

}  // namespace
}  // namespace rdip::replay_buffer
