// Test support: counts heap allocations (malloc, calloc, realloc, the aligned variants, and
// operator new, which calls malloc) made by this process while counting is on. Linking
// alloc_counter.cpp replaces the C allocator's entry points for the whole executable, forwarding
// to glibc's __libc_* functions, so link it into a dedicated test binary only.
#pragma once

#include <cstdint>

namespace rdip::nn::testing {

void start_counting_allocations();
// Stops counting and returns the number of allocations since start.
std::int64_t stop_counting_allocations();

}  // namespace rdip::nn::testing
