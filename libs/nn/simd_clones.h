// RDIP_NN_CLONES: compile a hot elementwise loop three times (baseline, x86-64-v3, x86-64-v4)
// and pick at load time (GCC target_clones, an ifunc), in portable x86-64 builds only; builds that
// already target AVX2 or better get the single version they compile. Put it on a plain function
// that calls an always_inline template body, so that each clone inlines its own copy.
#pragma once

#if defined(__x86_64__) && !defined(__AVX2__)
#define RDIP_NN_CLONES __attribute__((target_clones("default", "arch=x86-64-v3", "arch=x86-64-v4")))
#else
#define RDIP_NN_CLONES
#endif
