// Constants the libraries and services share, each defined once (C++20 <numbers>).
#pragma once

#include <numbers>

namespace rdip {

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kTwoPi = 2 * std::numbers::pi;  // exact: a double times 2

}  // namespace rdip
