// Matrix products of the layers: c = op(a) op(b), or c += op(a) op(b).
//
// float products run a GEMM kernel picked once, at first use, for the CPU the process runs on:
// portable x86-64 builds carry three (baseline SSE2, x86-64-v3 = AVX2+FMA, x86-64-v4 = AVX-512),
// an RDIP_NATIVE build carries only its own. All are Eigen 3.4's GEMM, compiled so that they never
// allocate for the shapes of our MLPs (see gemm_kernel.inc for why Eigen otherwise mallocs its
// packing buffers on every product, and what that costs). double products use Eigen directly;
// they serve the gradient checks, not speed.
//
// Contracts: operands are column-major with unit inner stride (Matrix, Map, column blocks);
// c must not alias a or b; shapes must agree (asserted, not checked in release builds).
// matmul is thread-safe on distinct outputs. matmul_reference is the plain triple loop (double
// accumulation) the kernels are tested against.
#pragma once

#include <string>
#include <vector>

#include "core/result.h"
#include "nn/types.h"

namespace rdip::nn {

enum class Transpose { kNo, kYes };
enum class Accumulate { kNo, kYes };

template <class S>
void matmul(const ConstMatrixRef<S>& a, Transpose op_a, const ConstMatrixRef<S>& b,
            Transpose op_b, MatrixRef<S> c, Accumulate accumulate = Accumulate::kNo);

template <class S>
void matmul_reference(const ConstMatrixRef<S>& a, Transpose op_a, const ConstMatrixRef<S>& b,
                      Transpose op_b, MatrixRef<S> c, Accumulate accumulate = Accumulate::kNo);

// The float kernels of this build.
enum class GemmKernel {
  kBuild,     // compiled with the build's flags (baseline x86-64, or -march=native)
  kX86_64V3,  // AVX2 + FMA; portable x86-64 builds only
  kX86_64V4,  // AVX-512; portable x86-64 builds only
};

struct GemmKernelInfo {
  GemmKernel kernel;
  std::string name;  // e.g. "x86-64-v4 (AVX512, FMA, AVX2, ...)"
  bool runnable;     // compiled in and supported by this CPU and OS
};

// Every kernel compiled into this build, runnable or not.
std::vector<GemmKernelInfo> gemm_kernels();
// The kernel float matmul uses now: the widest runnable one unless use_gemm_kernel changed it.
GemmKernel active_gemm_kernel();
std::string gemm_kernel_name(GemmKernel kernel);
// For tests and benchmarks: switch every later float matmul to `kernel`. Fails, changing
// nothing, when that kernel is not compiled in or this CPU cannot run it.
Status use_gemm_kernel(GemmKernel kernel);

}  // namespace rdip::nn
