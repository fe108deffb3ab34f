#include "sysid/excitation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <utility>
#include <vector>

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

// The arm (theta'' = u) under a command path that samples the program every `period` and
// delivers each command `delay` later, held until the next. Returns the seconds of the rests
// with the arm at rest as least squares needs it (|theta'| < 0.1 rad/s, u = 0), and the largest
// difference between the player's command and the program's.
struct Path { double free_swing, largest_difference; };
Path play(const Excitation& e, double period, double delay, bool player_on) {
  ExcitationPlayer player(e);
  const double dt = 1e-3, end = excitation_duration(e);
  double v = 0, applied = 0, next_sample = 0, free = 0, diff = 0;
  std::vector<std::pair<double, double>> in_flight;  // (arrival, u)
  for (int k = 0; k * dt < end; ++k) {
    const double t = k * dt;
    if (t >= next_sample - 1e-12) {
      const double u = player_on ? player.command(t, v) : excitation_u(e, t);
      diff = std::max(diff, std::abs(u - excitation_u(e, t)));
      in_flight.emplace_back(t + delay, u);
      next_sample += period;
    }
    while (!in_flight.empty() && in_flight.front().first <= t + 1e-12) {
      applied = in_flight.front().second;
      in_flight.erase(in_flight.begin());
    }
    v += applied * dt;
    if (excitation_rest(e, t) >= 0 && std::abs(v) < 0.1 && applied == 0) free += dt;
  }
  return {free, diff};
}

TEST(Excitation, RestsAreWhereTheProgramIsStill) {
  const auto e = parse_excitation("free-swing amplitude=8 pulse=0.1 rest=3 repeats=2 lead=0.5");
  ASSERT_TRUE(e) << e.message();
  EXPECT_EQ(excitation_rest(*e, 0.4), -1);        // lead
  EXPECT_EQ(excitation_rest(*e, 0.5 + 0.39), -1);  // doublet 0
  EXPECT_EQ(excitation_rest(*e, 0.5 + 0.41), 0);
  EXPECT_EQ(excitation_rest(*e, 0.5 + 3.4 + 0.79), -1);  // doublet 1
  EXPECT_EQ(excitation_rest(*e, 0.5 + 3.4 + 0.81), 1);
  EXPECT_EQ(excitation_rest(*e, 100), -1);
  const auto s = parse_excitation("sine duration=2 rest=3 lead=1");
  ASSERT_TRUE(s) << s.message();
  EXPECT_EQ(excitation_rest(*s, 2.9), -1);
  EXPECT_EQ(excitation_rest(*s, 3.1), 0);
  EXPECT_EQ(excitation_rest(*s, 6.1), -1);
}

// The recording of record_cli_test on a loaded CI machine: the recorder woke late, its
// doublets reached the rig late, the arm kept moving through the rests and least squares found
// 0.86 s of free swing of the 6 s. The player brakes the arm at each rest's start.
TEST(ExcitationPlayer, ALateCommandPathStillLeavesTheArmAtRestForTheFreeSwing) {
  const auto e = parse_excitation("free-swing amplitude=8 pulse=0.1 rest=3 repeats=2 lead=0.5");
  ASSERT_TRUE(e) << e.message();
  const double rests = 2 * 3.0;
  const Path on_time = play(*e, 1e-3, 1e-3, true);
  EXPECT_EQ(on_time.largest_difference, 0.0) << "with the commands on time the player is the program";
  EXPECT_GT(on_time.free_swing, 0.99 * rests);

  const Path late = play(*e, 0.017, 0.007, false), braked = play(*e, 0.017, 0.007, true);
  std::printf("free swing of %.1f s: on time %.3f s, late %.3f s, late with the brake %.3f s\n", rests,
              on_time.free_swing, late.free_swing, braked.free_swing);
  EXPECT_LT(late.free_swing, 0.6 * rests) << "the late path no longer loses the rests: the test shows nothing";
  EXPECT_GT(braked.free_swing, 0.85 * rests);
}

}  // namespace
}  // namespace rdip::sysid
