// Body of one float GEMM kernel; gemm_kernel_*.cpp define RDIP_NN_KERNEL and
// RDIP_NN_EIGEN_NAMESPACE and include this file, each compiled for its own instruction set.
//
// Two things make this safe and fast:
// - Eigen is renamed to a namespace of this translation unit (`#define Eigen ...` before its
//   headers). Eigen is header-only, so without the rename the AVX-512 instantiation of, say,
//   general_matrix_matrix_product<float,...>::run and the baseline one would share a mangled
//   name, and the linker would keep one of them for every caller (an ODR violation that means
//   SIGILL on older CPUs or SSE2 speed on new ones).
// - EIGEN_STACK_ALLOCATION_LIMIT is raised for this translation unit only. Eigen 3.4's
//   sequential GEMM packs both operands into buffers it declares with
//   ei_declare_aligned_stack_constructed_variable: alloca up to that limit (128 KiB by default),
//   aligned_malloc above it. Our products need more than 128 KiB (a 256 x 256 by 256 x 256 float
//   product packs 147 KiB + 256 KiB with AVX-512 blocking), so by default every product mallocs
//   and frees twice; above glibc's mmap threshold that is an mmap/munmap and page faults per call,
//   and measured on this machine it cut throughput from ~190 to ~32 GFLOP/s (AVX-512, 256-wide).
//   With 1 MiB per buffer the products of MLPs up to 512 wide at batch 512 never touch the heap;
//   larger ones fall back to malloc (correct, slower). Worst case is 2 MiB of stack per product:
//   a thread that runs rdip::nn needs the default 8 MiB stack, not a small custom one.
#include "nn/gemm_kernel.h"

#define EIGEN_STACK_ALLOCATION_LIMIT (1 << 20)
#define Eigen RDIP_NN_EIGEN_NAMESPACE
#include <Eigen/Core>

namespace rdip::nn::detail {

namespace {

using Mat = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic>;
using ConstMap = Eigen::Map<const Mat, 0, Eigen::OuterStride<>>;
using MutMap = Eigen::Map<Mat, 0, Eigen::OuterStride<>>;

template <class A, class B>
inline void assign_or_add(MutMap& c, const A& a, const B& b, bool accumulate) {
  if (accumulate) {
    c.noalias() += a * b;
  } else {
    c.noalias() = a * b;
  }
}

}  // namespace

void RDIP_NN_KERNEL(const GemmCall& g) {
  if (g.m == 0 || g.n == 0) return;
  MutMap c(g.c, g.m, g.n, Eigen::OuterStride<>(g.ldc));
  if (g.k == 0) {
    if (!g.accumulate) c.setZero();
    return;
  }
  const ConstMap a(g.a, g.trans_a ? g.k : g.m, g.trans_a ? g.m : g.k, Eigen::OuterStride<>(g.lda));
  const ConstMap b(g.b, g.trans_b ? g.n : g.k, g.trans_b ? g.k : g.n, Eigen::OuterStride<>(g.ldb));
  if (g.trans_a && g.trans_b) {
    assign_or_add(c, a.transpose(), b.transpose(), g.accumulate);
  } else if (g.trans_a) {
    assign_or_add(c, a.transpose(), b, g.accumulate);
  } else if (g.trans_b) {
    assign_or_add(c, a, b.transpose(), g.accumulate);
  } else {
    assign_or_add(c, a, b, g.accumulate);
  }
}

// What Eigen's packet code compiles to here (Eigen's own SimdInstructionSetsInUse omits AVX2 and
// FMA on x86-64-v3).
const char* RDIP_NN_KERNEL_SIMD() {
#if defined(EIGEN_VECTORIZE_AVX512)
  return "AVX-512";
#elif defined(EIGEN_VECTORIZE_AVX2) && defined(EIGEN_VECTORIZE_FMA)
  return "AVX2+FMA";
#elif defined(EIGEN_VECTORIZE_AVX)
  return "AVX";
#elif defined(EIGEN_VECTORIZE_SSE2)
  return "SSE2";
#elif defined(EIGEN_VECTORIZE)
  return Eigen::SimdInstructionSetsInUse();
#else
  return "scalar";
#endif
}

}  // namespace rdip::nn::detail
