#include "core/constants.h"
#include "sysid/fit_quality.h"

#include <gtest/gtest.h>

#include <cmath>

namespace rdip::sysid {
namespace {

// A swinging angle quantised to `step`: the floor is the step (the noise about the smooth
// signal is below it), and a fit error far above it is a misfit.
TEST(FitQuality, FloorIsTheEncoderStepAndAMisfitWarns) {
  constexpr double kStepA = kTwoPi / 8192, kStepB = kTwoPi / 4096;
  Recording r;
  Dataset d;
  for (int k = 0; k < 3000; ++k) {
    const double t = 1e-3 * k, a = -kPi + 0.3 * std::sin(6 * t), b = 0.2 * std::sin(13 * t);
    Sample s;
    s.t = t;
    s.alpha = kStepA * std::round(a / kStepA);
    s.beta = kStepB * std::round(b / kStepB);
    r.samples.push_back(s);
    d.t.push_back(t);
    d.alpha.x.push_back(a);
    d.beta.x.push_back(b);
  }
  const MeasurementFloor f = measurement_floor({r}, {d});
  EXPECT_NEAR(f.alpha_step, kStepA, 1e-9);
  EXPECT_NEAR(f.beta_step, kStepB, 1e-9);
  EXPECT_NEAR(f.alpha_noise, kStepA / std::sqrt(12.0), 0.2 * kStepA);  // uniform quantisation error
  EXPECT_EQ(f.alpha(), f.alpha_step);

  TrajectoryError good;
  good.rms_alpha = 1.2 * kStepA, good.rms_beta = 0.8 * kStepB;
  const FitQuality ok = assess_fit(good, f);
  EXPECT_TRUE(ok.fits);
  EXPECT_TRUE(ok.warning.empty());
  EXPECT_NEAR(ok.alpha_ratio, 1.2, 1e-9);

  TrajectoryError bad = good;
  bad.rms_beta = 8 * kStepB;  // one pendulum is enough
  const FitQuality no = assess_fit(bad, f);
  EXPECT_FALSE(no.fits);
  EXPECT_NE(no.warning.find("the model does not fit the data"), std::string::npos) << no.warning;
  FitQualityOptions loose;
  loose.max_floor_ratio = 10;
  EXPECT_TRUE(assess_fit(bad, f, loose).fits);
}

}  // namespace
}  // namespace rdip::sysid
