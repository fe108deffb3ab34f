// Physical parameters of the RDIP (paper Table 2, as corrected in ERRATA.md) and the lumped
// coefficients h1..h9 of Eq. (3). Plain data: no behaviour beyond validation and I/O.
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "core/result.h"

namespace rdip::model {

// SI units throughout. Defaults are the paper's identified values (Table 2).
struct Params {
  double M1 = 0.187;       // mass of pendulum 1 [kg]
  double M2 = 0.132;       // mass of pendulum 2 [kg]
  double Ixx1 = 1.0415e-3;  // inertia tensor of pendulum 1 [kg m^2]
  double Iyy1 = 4.3569e-3;
  double Izz1 = 3.3179e-3;
  double Ixz1 = 3.7770e-4;  // product of inertia (may be of either sign)
  double Ixx2 = 8.8210e-4;  // inertia tensor of pendulum 2 [kg m^2]
  double Iyy2 = 4.9793e-3;
  double Izz2 = 4.8178e-3;
  double Ixz2 = 1.9823e-4;
  double l1 = 0.072;    // pivot 1 to CoM 1 along the pendulum [m]
  double l2 = 0.133;    // pivot 2 to CoM 2 along the pendulum [m]
  double L1 = 0.1645;   // pivot 1 to pivot 2 [m]
  double R1 = 0.1625;   // arm axis to pivot 1, horizontal [m]
  double r1 = 0.1597;   // arm axis to CoM 1, horizontal [m]
  double r2 = 0.0209;   // horizontal offset of pendulum 2 [m]
  double c1 = 2.41e-6;  // viscous friction, joint 1 [N m s/rad]
  double c2 = 1.09e-6;  // viscous friction, joint 2 [N m s/rad]
  double g = 9.81;      // gravity [m/s^2]
};

// One named field of Params, for YAML I/O, --set NAME=VALUE and reports.
enum class FieldKind { kMass, kMoment, kProduct, kLength, kDamping, kGravity };
struct FieldInfo {
  std::string_view name;
  double Params::*member;
  FieldKind kind;
  std::string_view unit;
};
// All fields in Table 2 order.
const std::array<FieldInfo, 19>& param_fields();
const FieldInfo* find_field(std::string_view name);

// Every problem found, each naming the field and the allowed range; empty when valid.
// Rules: masses, principal moments and lengths > 0; products of inertia any finite value;
// damping >= 0; g > 0; everything finite; and the pendulums' mass matrix positive definite
// for every beta (h3*h6 > h4^2), without which Eq. (5) divides by zero.
std::vector<std::string> validate(const Params& p);
using rdip::join_problems;

// Reads a flat YAML map `NAME: value` over the defaults (keys not given keep their default).
// Unknown keys, non-numeric values and invalid results are errors naming the key.
Result<Params> load_params_yaml(const std::string& path);
Result<Params> parse_params_yaml(const std::string& text, const std::string& source = "<string>");
// Applies NAME=VALUE (as given to --set); the result is not validated here.
Status set_param(Params& p, std::string_view assignment);
// A tool's model from its options: the file at `path` (over Table 2) when path is not empty,
// else `base`; then each NAME=VALUE of `sets` in order. Errors are load_params_yaml's and
// set_param's. The result is not validated here (callers validate it with the rest of their config).
Result<Params> params_from_options(const std::string& path, const std::vector<std::string>& sets,
                                   const Params& base = {});
// Writes every field, in Table 2 order, with full precision; load_params_yaml reads it back exactly.
std::string to_yaml(const Params& p);

// Eq. (3).
struct Coefficients {
  double h1, h2, h3, h4, h5, h6, h7, h8, h9;
  double c1, c2;
  // ERRATA.md: the printed d2 has sin(2a+2b) where the Lagrangian gives sin(2a+b). The printed
  // form is kept only as a negative control for tests.
  bool printed_d2 = false;
};
Coefficients coefficients(const Params& p);

}  // namespace rdip::model
