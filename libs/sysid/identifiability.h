// Which parameters the data determines (paper §2.2: "a unique set of parameters may not be
// guaranteed"; Eq. 8: zeta fixes only combinations). From the fit's Jacobian J (residuals x free
// parameters, each column per change of the parameter by its start value): the singular values
// of J say how many independent combinations the data pins down, the right singular vectors of
// the small ones name the combinations it does not (weights in units of each parameter's start
// value; where several are small, any rotation within their span is as good), and (J^T J)^-1 scaled by the residual
// variance gives each parameter's standard error (indicative: it treats residuals as independent).
#pragma once

#include <string>
#include <vector>

namespace rdip::sysid {

struct ParameterIdentifiability {
  std::string name;
  double value = 0;
  double relative_std = 0;  // standard error / |value| (infinite when not determined at all)
  bool determined = false;  // relative_std below the threshold
};

struct UndeterminedDirection {
  double singular_value = 0;  // relative to the largest
  std::vector<std::pair<std::string, double>> combination;  // parameter, weight (|weight| >= 0.1)
  std::vector<double> vector;  // the unit right singular vector, one weight per parameter
};

struct IdentifiabilityReport {
  std::vector<double> singular_values;  // relative to the largest, descending
  std::vector<ParameterIdentifiability> parameters;
  std::vector<UndeterminedDirection> undetermined;  // singular value below `direction_cutoff`
  double residual_rms = 0;                          // [rad]
};

struct IdentifiabilityOptions {
  double threshold = 0.05;         // relative standard error at or below this: determined
  double direction_cutoff = 1e-3;  // relative singular value below this: a direction the data misses
};

// names, values and scales per column of J (row-major, rows x names.size()).
IdentifiabilityReport identifiability(const std::vector<double>& jacobian, std::size_t rows,
                                      const std::vector<std::string>& names, const std::vector<double>& values,
                                      const std::vector<double>& scales, double residual_rms,
                                      const IdentifiabilityOptions& o = {});

}  // namespace rdip::sysid
