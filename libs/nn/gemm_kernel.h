// Internal ABI between gemm.cpp and the float GEMM kernels (gemm_kernel.inc), one per
// instruction set. Deliberately free of Eigen: each kernel translation unit compiles Eigen inside
// a namespace of its own (see gemm_kernel.inc), so nothing Eigen-typed may cross this line.
#pragma once

#include <cstddef>

namespace rdip::nn::detail {

// c (m x n, leading dimension ldc) = op(a) * op(b), or += when accumulate. Column-major operands;
// op(a) is m x k, op(b) is k x n; a is stored m x k (k x m when trans_a), likewise b.
struct GemmCall {
  std::ptrdiff_t m = 0, n = 0, k = 0;
  const float* a = nullptr;
  std::ptrdiff_t lda = 0;
  bool trans_a = false;
  const float* b = nullptr;
  std::ptrdiff_t ldb = 0;
  bool trans_b = false;
  float* c = nullptr;
  std::ptrdiff_t ldc = 0;
  bool accumulate = false;
};

using GemmFn = void (*)(const GemmCall&);

// Compiled with the build's own flags (baseline x86-64 in portable builds, -march=native with
// RDIP_NATIVE).
void gemm_f32_build(const GemmCall& call);
const char* gemm_f32_build_simd();  // "AVX-512", "AVX2+FMA", "SSE2", ...
#if RDIP_NN_GEMM_DISPATCH
void gemm_f32_x86_64_v3(const GemmCall& call);  // -march=x86-64-v3: AVX2, FMA
void gemm_f32_x86_64_v4(const GemmCall& call);  // -march=x86-64-v4: AVX-512 F/BW/CD/DQ/VL
const char* gemm_f32_x86_64_v3_simd();
const char* gemm_f32_x86_64_v4_simd();
#endif

}  // namespace rdip::nn::detail
