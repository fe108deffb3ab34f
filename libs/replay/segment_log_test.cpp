#include "replay/segment_log.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <thread>

namespace rdip::replay {
namespace {

namespace fs = std::filesystem;

std::string fresh_base(const std::string& name) {
  const fs::path dir = fs::path(testing::TempDir()) / ("segment_log_buffer_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return (dir / "buffer.snapshot").string();
}

std::vector<std::uint32_t> read_all(const std::string& path, SegmentRead* info = nullptr) {
  std::vector<std::uint32_t> got;
  auto r = read_segment(path, [&](const std::uint8_t* p, std::size_t n) {
    EXPECT_EQ(n, 4u * 3);
    std::uint32_t v[3];
    std::memcpy(v, p, sizeof v);
    EXPECT_EQ(v[1], v[0] * 2);
    got.push_back(v[0]);
    return Status::Ok();
  });
  EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.message());
  if (r.ok() && info) *info = *r;
  return got;
}

void append_value(SegmentLog& log, std::uint32_t i) {
  const std::uint32_t v[3] = {i, 2 * i, 7};
  log.append(reinterpret_cast<const std::uint8_t*>(v), sizeof v);
}

bool durable_within(const SegmentLog& log, std::uint64_t ticket) {
  for (int i = 0; i < 500 && log.durable() < ticket; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  return log.durable() >= ticket;
}

TEST(SegmentLog, RecordsBecomeDurableInOrderAndReadBack) {
  const std::string base = fresh_base("order");
  auto log = SegmentLog::open(base, 3);
  ASSERT_TRUE(log.ok()) << log.message();
  for (std::uint32_t i = 0; i < 1000; ++i) append_value(**log, i);
  ASSERT_TRUE(durable_within(**log, 1000));
  EXPECT_TRUE((*log)->error().ok());
  EXPECT_EQ((*log)->bytes(), 1000u * (16 + 12));
  const auto got = read_all(segment_path(base, 3));
  ASSERT_EQ(got.size(), 1000u);
  for (std::uint32_t i = 0; i < 1000; ++i) EXPECT_EQ(got[i], i);
  EXPECT_EQ(list_segments(base), (std::vector<std::uint64_t>{3}));
}

TEST(SegmentLog, RotationSyncsTheSegmentAndRemovalKeepsTheNewer) {
  const std::string base = fresh_base("rotate");
  auto log = SegmentLog::open(base, 0);
  ASSERT_TRUE(log.ok());
  for (std::uint32_t i = 0; i < 10; ++i) append_value(**log, i);
  auto next = (*log)->rotate();
  ASSERT_TRUE(next.ok());
  EXPECT_EQ(*next, 1u);
  EXPECT_EQ((*log)->durable(), 10u);  // rotate() returns with everything before it synced
  for (std::uint32_t i = 10; i < 15; ++i) append_value(**log, i);
  ASSERT_TRUE(durable_within(**log, 15));
  EXPECT_EQ(list_segments(base), (std::vector<std::uint64_t>{0, 1}));
  EXPECT_EQ(read_all(segment_path(base, 0)).size(), 10u);
  (*log)->remove_before(1);
  EXPECT_EQ(list_segments(base), (std::vector<std::uint64_t>{1}));
  EXPECT_EQ((*log)->bytes(), 5u * 28);
  const auto got = read_all(segment_path(base, 1));
  ASSERT_EQ(got.size(), 5u);
  EXPECT_EQ(got.front(), 10u);
  // Unrelated files beside it are not segments.
  std::ofstream(base + ".log.tmp") << "x";
  std::ofstream(base + ".logx.4") << "x";
  EXPECT_EQ(list_segments(base), (std::vector<std::uint64_t>{1}));
}

// A rotation while the writer thread holds records it has taken but not yet written: they go
// into the segment they were appended to, never into the next one (the snapshot beside a
// rotation holds them: a record in the new segment too would be restored twice, as a buffer
// killed in a durability test once did). The writer is held inside that moment by its hook.
TEST(SegmentLog, ARecordAppendedBeforeARotationIsNeverInTheNextSegment) {
  const std::string base = fresh_base("race");
  std::atomic<int> took{0};
  auto log = SegmentLog::open(base, 0, [&] {
    if (took++ == 0) std::this_thread::sleep_for(std::chrono::milliseconds(200));
  });
  ASSERT_TRUE(log.ok());
  append_value(**log, 0);
  for (int i = 0; i < 200 && took.load() == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  ASSERT_EQ(took.load(), 1);  // the writer has taken record 0 and waits in the hook
  auto next = (*log)->rotate();
  ASSERT_TRUE(next.ok());
  append_value(**log, 1);
  ASSERT_TRUE(durable_within(**log, 2));
  EXPECT_EQ(read_all(segment_path(base, 0)), (std::vector<std::uint32_t>{0}));
  EXPECT_EQ(read_all(segment_path(base, 1)), (std::vector<std::uint32_t>{1}));
}

TEST(SegmentLog, ATornTailIsDroppedAndCounted) {
  const std::string base = fresh_base("torn");
  {
    auto log = SegmentLog::open(base, 0);
    ASSERT_TRUE(log.ok());
    for (std::uint32_t i = 0; i < 4; ++i) append_value(**log, i);
  }  // the destructor syncs what was appended
  const std::string path = segment_path(base, 0);
  const auto whole = fs::file_size(path);
  ASSERT_EQ(whole, 4u * 28);
  // A kill in the middle of the last record's write: 5 bytes of it are missing.
  fs::resize_file(path, whole - 5);
  SegmentRead info;
  EXPECT_EQ(read_all(path, &info).size(), 3u);
  EXPECT_EQ(info.records, 3u);
  EXPECT_EQ(info.torn_bytes, 28u - 5);
  // A flipped byte in a payload fails its checksum: that record and the rest are dropped.
  fs::resize_file(path, 3 * 28);
  {
    std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(28 + 16 + 1);
    f.put('\x55');
  }
  EXPECT_EQ(read_all(path, &info).size(), 1u);
  EXPECT_EQ(info.torn_bytes, 2u * 28);
}

TEST(SegmentLog, AnErrorFromTheReaderStopsTheReadNamingTheRecord) {
  const std::string base = fresh_base("reader_error");
  {
    auto log = SegmentLog::open(base, 0);
    ASSERT_TRUE(log.ok());
    for (std::uint32_t i = 0; i < 3; ++i) append_value(**log, i);
  }
  int seen = 0;
  auto r = read_segment(segment_path(base, 0), [&](const std::uint8_t*, std::size_t) {
    return ++seen == 2 ? Status(Error{"bad layout"}) : Status::Ok();
  });
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("record 1: bad layout"), std::string::npos) << r.message();
  EXPECT_FALSE(SegmentLog::open(base + "_no/such/dir/x", 0).ok());
}

}  // namespace
}  // namespace rdip::replay
