#include "sysid/excitation.h"

#include <gtest/gtest.h>

#include <cmath>

namespace rdip::sysid {
namespace {

// Integrates u(t) twice at 1 ms: (final speed, final position, peak speed).
struct Motion { double v, x, peak; };
Motion integrate(const Excitation& e) {
  Motion m{0, 0, 0};
  const double dt = 1e-4, end = excitation_duration(e);
  for (double t = 0; t < end; t += dt) {
    m.v += excitation_u(e, t + dt / 2) * dt;
    m.x += m.v * dt;
    m.peak = std::max(m.peak, std::abs(m.v));
  }
  return m;
}

TEST(Excitation, FreeSwingLeavesTheArmAtRestWhereItStarted) {
  const auto e = parse_excitation("free-swing amplitude=40 pulse=0.1 rest=1 repeats=3");
  ASSERT_TRUE(e) << e.message();
  EXPECT_DOUBLE_EQ(excitation_duration(*e), 1.0 + (0.4 + 1) + (0.8 + 1) + (1.2 + 1));
  const Motion m = integrate(*e);
  EXPECT_NEAR(m.v, 0, 1e-3);
  EXPECT_NEAR(m.x, 0, 1e-3);
  EXPECT_NEAR(m.peak, excitation_peak_speed(*e), 0.01);
  EXPECT_EQ(excitation_u(*e, 0.5), 0.0);    // lead
  EXPECT_EQ(excitation_u(*e, 1.05), 40.0);  // first pulse
  EXPECT_EQ(excitation_u(*e, 1.2), -40.0);
  EXPECT_EQ(excitation_u(*e, 1.6), 0.0);    // rest
}

TEST(Excitation, SineIsFigureThreesTwoSeconds) {
  const auto e = parse_excitation("sine");
  ASSERT_TRUE(e) << e.message();
  EXPECT_NEAR(excitation_u(*e, 1.0 + 0.25), 10.0, 1e-9);
  EXPECT_EQ(excitation_u(*e, 1.0 + 2.5), 0.0);
  EXPECT_NEAR(integrate(*e).peak, excitation_peak_speed(*e), 0.01);
}

TEST(Excitation, SpecRoundTripsAndBadSpecsNameTheProblem) {
  for (const char* s : {"none duration=5 lead=0", "sine amplitude=20 frequency=0.5 duration=2 rest=3 lead=1",
                        "free-swing amplitude=40 pulse=0.15 rest=4 repeats=3 lead=1"}) {
    auto e = parse_excitation(s);
    ASSERT_TRUE(e) << s << ": " << e.message();
    auto back = parse_excitation(to_string(*e));
    ASSERT_TRUE(back) << back.message();
    EXPECT_EQ(to_string(*back), to_string(*e));
  }
  auto err = [](const char* s) { return parse_excitation(s).message(); };
  EXPECT_NE(err("chirp").find("unknown kind 'chirp'"), std::string::npos);
  EXPECT_NE(err("sine ampl=3").find("unknown key 'ampl'"), std::string::npos);
  EXPECT_NE(err("sine amplitude=x").find("not a number"), std::string::npos);
  EXPECT_NE(err("free-swing pulse=-1").find("pulse must be in"), std::string::npos);
  EXPECT_NE(err("free-swing repeats=1.5").find("whole number"), std::string::npos);
  EXPECT_NE(err("").find("empty"), std::string::npos);
  EXPECT_NE(err("none duration=2 duration=5").find("duration is given twice"), std::string::npos);
  EXPECT_NE(err("free-swing repeats=1e12").find("repeats must be in [1, 100], got 1e12"), std::string::npos);
  EXPECT_NE(err("sine amplitude=nan").find("not a number"), std::string::npos);
}

}  // namespace
}  // namespace rdip::sysid
