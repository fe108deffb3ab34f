#include "core/binary_io.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace rdip {
namespace {

TEST(BinaryIo, RoundTrip) {
  BinaryWriter w;
  w.put<std::uint32_t>(7);
  w.put<double>(2.5);
  w.put_vector(std::vector<float>{1, 2, 3});
  w.put_string("hello");
  BinaryReader r(w.bytes());
  std::uint32_t a;
  double b;
  std::vector<float> c;
  std::string d;
  ASSERT_TRUE(r.get(a).ok());
  ASSERT_TRUE(r.get(b).ok());
  ASSERT_TRUE(r.get_vector(c, 10).ok());
  ASSERT_TRUE(r.get_string(d).ok());
  EXPECT_EQ(a, 7u);
  EXPECT_EQ(b, 2.5);
  EXPECT_EQ(c, (std::vector<float>{1, 2, 3}));
  EXPECT_EQ(d, "hello");
  EXPECT_EQ(r.left(), 0u);
}

TEST(BinaryIo, TruncatedAndMisshapenAreErrors) {
  BinaryWriter w;
  w.put_vector(std::vector<float>{1, 2, 3});
  auto bytes = w.bytes();
  bytes.pop_back();
  BinaryReader r(bytes, "x.bin");
  std::vector<float> v;
  auto s = r.get_vector(v, 10);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("x.bin: truncated"), std::string::npos);
  BinaryReader r2(w.bytes());
  float f[2];
  auto s2 = r2.get_array(f, 2);
  ASSERT_FALSE(s2.ok());
  EXPECT_NE(s2.message().find("3 elements where 2"), std::string::npos);
  BinaryReader r3(w.bytes());
  EXPECT_FALSE(r3.get_vector(v, 2).ok());  // longer than allowed
}

TEST(BinaryIo, AtomicWriteReplacesAndFailureKeepsTheOldFile) {
  const std::string dir = testing::TempDir() + "binary_io_test";
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/file.bin";
  ASSERT_TRUE(write_file_atomically(path, {1, 2, 3}).ok());
  ASSERT_TRUE(write_file_atomically(path, {4, 5}).ok());
  auto back = read_file(path);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(*back, (std::vector<std::uint8_t>{4, 5}));
  auto bad = write_file_atomically(dir + "/no/such/dir/file.bin", {1});
  EXPECT_FALSE(bad.ok());
  EXPECT_FALSE(read_file(dir + "/missing.bin").ok());
  for (const auto& e : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
}

TEST(BinaryIo, ACurveIsCutBackToTheResumedIteration) {
  // Its own folder: ctest runs the tests of this file at once, and the test above checks that
  // its folder holds no temporary file.
  const std::string dir = testing::TempDir() + "binary_io_curve_test";
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/curve.csv";
  ASSERT_TRUE(write_text_atomically(path, "iteration,score\n0,,1\n1,2.5\n2,3.5\n\n# note\n10,4\n3,5\n").ok());
  ASSERT_TRUE(cut_curve(path, 2).ok());
  auto back = read_file(path);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(std::string(back->begin(), back->end()), "iteration,score\n0,,1\n1,2.5\n2,3.5\n# note\n");
  EXPECT_FALSE(cut_curve(dir + "/no/such/dir/curve.csv", 1).ok());
}

}  // namespace
}  // namespace rdip
