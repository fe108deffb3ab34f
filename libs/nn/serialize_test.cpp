#include "nn/serialize.h"

#include <gtest/gtest.h>

#include <sstream>

namespace rdip::nn {
namespace {

TEST(nnSerialize, RoundTripsEveryType) {
  std::stringstream ss;
  const float f[3] = {1.5f, -2.0f, 3.25f};
  const double d[2] = {1e-300, -7.0};
  const std::int64_t i[1] = {-42};
  ASSERT_TRUE(write_record<float>(ss, "f", f, 3).ok());
  ASSERT_TRUE(write_record<double>(ss, "d", d, 2).ok());
  ASSERT_TRUE(write_record<std::int64_t>(ss, "i", i, 1).ok());
  float f2[3];
  double d2[2];
  ASSERT_TRUE(read_record<float>(ss, "f", f2, 3).ok());
  ASSERT_TRUE(read_record<double>(ss, "d", d2, 2).ok());
  const auto i2 = read_int64_record(ss, "i", 4);
  ASSERT_TRUE(i2.ok());
  EXPECT_EQ(f2[2], 3.25f);
  EXPECT_EQ(d2[0], 1e-300);
  EXPECT_EQ((*i2)(0), -42);
}

TEST(nnSerialize, MismatchesAreErrorsThatSayWhatDiffered) {
  std::stringstream ss;
  const float f[2] = {1, 2};
  ASSERT_TRUE(write_record<float>(ss, "w", f, 2).ok());
  const std::string bytes = ss.str();
  float out[3] = {9, 9, 9};
  auto read_as = [&](auto* dst, const char* name, Index n) {
    std::stringstream in(bytes);
    return read_record(in, name, dst, n);
  };
  const Status name = read_as(out, "v", 2);
  EXPECT_NE(name.message().find("found record 'w'"), std::string::npos) << name.message();
  const Status count = read_as(out, "w", 3);
  EXPECT_NE(count.message().find("holds 2 values, expected 3"), std::string::npos) << count.message();
  double dout[2];
  const Status type = read_as(dout, "w", 2);
  EXPECT_NE(type.message().find("holds float32, expected float64"), std::string::npos) << type.message();
  std::stringstream truncated(bytes.substr(0, bytes.size() - 1));
  const Status trunc = read_record<float>(truncated, "w", out, 2);
  EXPECT_NE(trunc.message().find("truncated"), std::string::npos) << trunc.message();
  std::stringstream garbage("not a record at all");
  EXPECT_FALSE(read_record<float>(garbage, "w", out, 2).ok());
  std::stringstream empty;
  EXPECT_FALSE(read_record<float>(empty, "w", out, 2).ok());
  EXPECT_EQ(out[0], 9.0f);  // never written on error
}

}  // namespace
}  // namespace rdip::nn
