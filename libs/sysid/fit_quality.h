// Whether a fit explains the data (issue 26): the trajectory fit's residual against what the
// encoders' resolution and the measurement noise explain. A model that cannot reproduce the
// plant (a length held at a wrong value, a missing effect) leaves a residual many encoder
// counts wide; then the identifiability's standard errors (identifiability.h) measure the
// scatter around the wrong model and say nothing about how far the parameters are off.
#pragma once

#include <string>
#include <vector>

#include "sysid/dataset.h"
#include "sysid/fit.h"
#include "sysid/recording.h"

namespace rdip::sysid {

// Per pendulum angle: the encoder's step (the smallest nonzero change between samples) and the
// rms of the recorded angle about its filtered version (quantisation and noise together).
struct MeasurementFloor {
  double alpha_step = 0, beta_step = 0;    // [rad]
  double alpha_noise = 0, beta_noise = 0;  // [rad] rms
  // What the measurement explains of a trajectory residual: max(step, noise rms).
  double alpha() const;
  double beta() const;
};
// Over every recording (its raw angles) and its dataset (the filtered ones), the largest step
// and noise. recordings[i] belongs to data[i].
MeasurementFloor measurement_floor(const std::vector<Recording>& recordings, const std::vector<Dataset>& data);

struct FitQualityOptions {
  // A residual rms above this many times the floor on either pendulum: the model does not fit.
  // With the plant's own parameters the fit's residual is about one count (docs/sysid.md).
  double max_floor_ratio = 5.0;
};

struct FitQuality {
  MeasurementFloor floor;
  double alpha_ratio = 0, beta_ratio = 0;  // fit rms / floor
  bool fits = true;
  std::string warning;  // one line when it does not fit; empty otherwise
};
FitQuality assess_fit(const TrajectoryError& fit_error, const MeasurementFloor& floor, const FitQualityOptions& o = {});

}  // namespace rdip::sysid
