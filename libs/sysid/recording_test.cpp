#include "core/constants.h"
#include "sysid/recording.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace rdip::sysid {
namespace {

// A free swing of both pendulums about the hanging position, 1 kHz.
Recording swing(double seconds) {
  Recording r{"rig0", "none duration=3 lead=0", "test", {}};
  for (int k = 0; k < static_cast<int>(seconds * 1000); ++k) {
    const double t = k * 1e-3;
    Sample s;
    s.t = t, s.seq = k;
    s.alpha = -kPi + 0.3 * std::sin(5.84 * t);
    s.beta = 0.2 * std::sin(13.46 * t);
    r.samples.push_back(s);
  }
  return r;
}

bool mentions(const std::vector<std::string>& problems, const std::string& what) {
  for (const auto& p : problems)
    if (p.find(what) != std::string::npos) return true;
  return false;
}

TEST(Recording, CsvRoundTripsThroughAFile) {
  const auto r = swing(3);
  const auto path = (std::filesystem::temp_directory_path() / "rdip_recording_test.csv").string();
  ASSERT_TRUE(write_csv(r, path));
  auto back = read_csv(path);
  ASSERT_TRUE(back) << back.message();
  EXPECT_EQ(back->rig, "rig0");
  EXPECT_EQ(back->excitation, r.excitation);
  ASSERT_EQ(back->samples.size(), r.samples.size());
  EXPECT_NEAR(back->samples[1234].alpha, r.samples[1234].alpha, 1e-8);
  EXPECT_TRUE(check_recording(*back).empty());
  std::filesystem::remove(path);
}

TEST(Recording, StreamingWriterAppearsOnlyWhenFinished) {
  const auto path = (std::filesystem::temp_directory_path() / "rdip_recording_stream.csv").string();
  std::filesystem::remove(path);
  {
    auto w = CsvRecordingWriter::open(path, swing(0));
    ASSERT_TRUE(w) << w.message();
    ASSERT_TRUE(w->append(swing(0.01).samples[3]));
    EXPECT_FALSE(std::filesystem::exists(path));
  }  // abandoned: nothing under the final name
  EXPECT_FALSE(std::filesystem::exists(path));
  auto w = CsvRecordingWriter::open(path, swing(0));
  ASSERT_TRUE(w);
  for (const auto& s : swing(0.5).samples) ASSERT_TRUE(w->append(s));
  ASSERT_TRUE(w->finish());
  auto back = read_csv(path);
  ASSERT_TRUE(back) << back.message();
  EXPECT_EQ(back->samples.size(), 500u);
  std::filesystem::remove(path);
}

TEST(Recording, BadFilesGetErrorsNamingLineAndColumn) {
  std::string good = csv_header(swing(0)) + csv_row(swing(0.01).samples[0]);
  EXPECT_TRUE(parse_csv(good));
  auto err = [](const std::string& text) { auto r = parse_csv(text, "f.csv"); return r ? std::string() : r.message(); };
  EXPECT_NE(err("t,seq,theta,beta\n").find("'alpha' is missing"), std::string::npos);
  EXPECT_NE(err("# x\n").find("no column line"), std::string::npos);
  std::string row = csv_row(swing(0.01).samples[0]);
  EXPECT_NE(err(csv_header(swing(0)) + "0.0,0,0,nan,0,0,0,0,0,0,0\n").find("column 'alpha' is nan"), std::string::npos);
  EXPECT_NE(err(csv_header(swing(0)) + "0.0,0,0,x,0,0,0,0,0,0,0\n").find("f.csv:6: column 'alpha': 'x'"),
            std::string::npos);
  EXPECT_NE(err(csv_header(swing(0)) + "0.0,0,0,0\n").find("4 fields"), std::string::npos);
  EXPECT_NE(err(csv_header(swing(0)) + row + row).find("does not increase"), std::string::npos);
}

TEST(Recording, ChecksFindGapsShortnessSaturationAndDeadEncoders) {
  EXPECT_TRUE(mentions(check_recording(swing(1)), "too short"));
  auto gap = swing(3);
  gap.samples.erase(gap.samples.begin() + 1000, gap.samples.begin() + 1010);
  EXPECT_TRUE(mentions(check_recording(gap), "gap of 11 ms at t = 0.999"));
  auto sat = swing(3);
  for (auto& s : sat.samples) s.alpha = std::min(s.alpha, -kPi + 0.2);  // clipped at the top
  EXPECT_TRUE(mentions(check_recording(sat), "alpha is saturated"));
  auto dead = swing(3);
  for (auto& s : dead.samples) s.beta = 0.0;
  EXPECT_TRUE(mentions(check_recording(dead), "beta never changes"));
  auto lost = swing(3);
  lost.samples[200].flags = 16;
  EXPECT_TRUE(mentions(check_recording(lost), "1 samples flagged"));
  EXPECT_TRUE(check_recording(swing(3)).empty());
}

}  // namespace
}  // namespace rdip::sysid
