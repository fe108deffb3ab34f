// A validate()'s range check on a count or a size, in the words every config uses.
#pragma once

#include <string>
#include <vector>

namespace rdip {

// Adds "NAME must be in [LO, HI], got V" to `problems` when v is outside [lo, hi].
inline void check_range(std::vector<std::string>& problems, const std::string& name, long long v, long long lo,
                        long long hi) {
  if (v < lo || v > hi)
    problems.push_back(name + " must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + std::to_string(v));
}

}  // namespace rdip
