// Domain randomisation around the rig's parameters, wider where the identification was unsure
// (issue 28): from `rdip identify --report`'s JSON, each parameter's own spread for the stages
// that train under parameter error (the DAgger stage's spread rounds, the ES stage's second
// part), as env::EnvOptions::field_spread. The rule, for each parameter in the report's
// "parameters" list:
//   - fitted and determined (its relative standard error at or below identify's --threshold):
//     three standard errors, at least `base` (a determined parameter is still off by its error);
//   - fitted but not determined: `undetermined` (0.2: the data says little about it);
//   - not fitted (given by --params/--set, or held at the start): `base`.
// Parameters the report does not list were held at their start: `base`. g is never spread.
#pragma once

#include <array>
#include <string>

#include "core/result.h"

namespace rdip::recipe {

using FieldSpread = std::array<double, 19>;  // model::param_fields order

struct SpreadRule {
  double base = 0.10;
  double undetermined = 0.20;
  double std_factor = 3.0;
  double at_most = 0.5;  // no spread beyond this
};

// Errors: unreadable, not JSON, no "parameters" list, an entry without a known "name" or with a
// "relative_std" that is not a non-negative number; each names the file.
Result<FieldSpread> spread_from_identify_report(const std::string& path, const SpreadRule& rule = {});

// "Ixx1 +-12 %, Iyy1 +-20 %": the parameters whose spread is above `base` (for the log).
std::string wider_than(const FieldSpread& s, double base);

}  // namespace rdip::recipe
