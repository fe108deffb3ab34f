#include "nn/gemm.h"

#include <atomic>
#include <cassert>

#include "nn/gemm_kernel.h"

namespace rdip::nn {

namespace {

struct KernelEntry {
  GemmKernel kernel;
  const char* label;
  detail::GemmFn fn;
  const char* (*simd)();
  bool (*supported)();
};

bool always() { return true; }
#if RDIP_NN_GEMM_DISPATCH
// __builtin_cpu_supports also checks that the OS saves the AVX / AVX-512 register state.
// __builtin_cpu_init makes the answer valid even when asked from another static initialiser.
bool has_v3() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("x86-64-v3");
}
bool has_v4() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("x86-64-v4");
}
#endif

const std::vector<KernelEntry>& registry() {
  static const std::vector<KernelEntry> entries = {
#if RDIP_NN_GEMM_DISPATCH
      {GemmKernel::kBuild, "x86-64", detail::gemm_f32_build, detail::gemm_f32_build_simd,
       always},
      {GemmKernel::kX86_64V3, "x86-64-v3", detail::gemm_f32_x86_64_v3,
       detail::gemm_f32_x86_64_v3_simd, has_v3},
      {GemmKernel::kX86_64V4, "x86-64-v4", detail::gemm_f32_x86_64_v4,
       detail::gemm_f32_x86_64_v4_simd, has_v4},
#else
      {GemmKernel::kBuild, "build", detail::gemm_f32_build, detail::gemm_f32_build_simd, always},
#endif
  };
  return entries;
}

const KernelEntry* find(GemmKernel k) {
  for (const auto& e : registry()) {
    if (e.kernel == k) return &e;
  }
  return nullptr;
}

// One product through each runnable kernel, so that Eigen's lazily initialised statics (the
// cache sizes behind its blocking) are set before two threads can race on them. 24^3 is large
// enough to take Eigen's blocked GEMM path.
void warm_up(const KernelEntry& e) {
  constexpr std::ptrdiff_t n = 24;
  std::vector<float> a(n * n, 1.0f), c(n * n);
  detail::GemmCall call;
  call.m = call.n = call.k = n;
  call.a = call.b = a.data();
  call.lda = call.ldb = call.ldc = n;
  call.c = c.data();
  e.fn(call);
}

std::atomic<const KernelEntry*>& active() {
  static std::atomic<const KernelEntry*> entry = [] {
    const KernelEntry* best = &registry().front();
    for (const auto& e : registry()) {
      if (!e.supported()) continue;
      warm_up(e);
      best = &e;  // registry is ordered narrowest to widest
    }
    return best;
  }();
  return entry;
}

}  // namespace

std::vector<GemmKernelInfo> gemm_kernels() {
  std::vector<GemmKernelInfo> out;
  for (const auto& e : registry()) out.push_back({e.kernel, gemm_kernel_name(e.kernel), e.supported()});
  return out;
}

GemmKernel active_gemm_kernel() { return active().load(std::memory_order_relaxed)->kernel; }

std::string gemm_kernel_name(GemmKernel kernel) {
  const KernelEntry* e = find(kernel);
  if (e == nullptr) return "not compiled in";
  return std::string(e->label) + " (" + e->simd() + ")";
}

Status use_gemm_kernel(GemmKernel kernel) {
  auto& current = active();
  const KernelEntry* e = find(kernel);
  if (e == nullptr) {
    return Error{"use_gemm_kernel: kernel " + std::to_string(static_cast<int>(kernel)) +
                 " is not compiled into this build (RDIP_NATIVE builds carry one kernel)"};
  }
  if (!e->supported()) {
    return Error{"use_gemm_kernel: this CPU cannot run " + gemm_kernel_name(kernel)};
  }
  current.store(e, std::memory_order_relaxed);
  return Status::Ok();
}

namespace {

template <class S>
void check_shapes([[maybe_unused]] const ConstMatrixRef<S>& a, [[maybe_unused]] Transpose op_a,
                  [[maybe_unused]] const ConstMatrixRef<S>& b, [[maybe_unused]] Transpose op_b,
                  [[maybe_unused]] const MatrixRef<S>& c) {
  [[maybe_unused]] const Index m = op_a == Transpose::kYes ? a.cols() : a.rows();
  [[maybe_unused]] const Index ka = op_a == Transpose::kYes ? a.rows() : a.cols();
  [[maybe_unused]] const Index kb = op_b == Transpose::kYes ? b.cols() : b.rows();
  [[maybe_unused]] const Index n = op_b == Transpose::kYes ? b.rows() : b.cols();
  assert(ka == kb && c.rows() == m && c.cols() == n);
}

}  // namespace

template <>
void matmul<float>(const ConstMatrixRef<float>& a, Transpose op_a, const ConstMatrixRef<float>& b,
                   Transpose op_b, MatrixRef<float> c, Accumulate accumulate) {
  check_shapes<float>(a, op_a, b, op_b, c);
  detail::GemmCall call;
  call.m = c.rows();
  call.n = c.cols();
  call.k = op_a == Transpose::kYes ? a.rows() : a.cols();
  call.a = a.data();
  call.lda = a.outerStride();
  call.trans_a = op_a == Transpose::kYes;
  call.b = b.data();
  call.ldb = b.outerStride();
  call.trans_b = op_b == Transpose::kYes;
  call.c = c.data();
  call.ldc = c.outerStride();
  call.accumulate = accumulate == Accumulate::kYes;
  active().load(std::memory_order_relaxed)->fn(call);
}

template <>
void matmul<double>(const ConstMatrixRef<double>& a, Transpose op_a,
                    const ConstMatrixRef<double>& b, Transpose op_b, MatrixRef<double> c,
                    Accumulate accumulate) {
  check_shapes<double>(a, op_a, b, op_b, c);
  if (accumulate == Accumulate::kNo) c.setZero();
  const bool ta = op_a == Transpose::kYes, tb = op_b == Transpose::kYes;
  if (ta && tb) {
    c.noalias() += a.transpose() * b.transpose();
  } else if (ta) {
    c.noalias() += a.transpose() * b;
  } else if (tb) {
    c.noalias() += a * b.transpose();
  } else {
    c.noalias() += a * b;
  }
}

template <class S>
void matmul_reference(const ConstMatrixRef<S>& a, Transpose op_a, const ConstMatrixRef<S>& b,
                      Transpose op_b, MatrixRef<S> c, Accumulate accumulate) {
  check_shapes<S>(a, op_a, b, op_b, c);
  const Index k = op_a == Transpose::kYes ? a.rows() : a.cols();
  for (Index j = 0; j < c.cols(); ++j) {
    for (Index i = 0; i < c.rows(); ++i) {
      double sum = accumulate == Accumulate::kYes ? static_cast<double>(c(i, j)) : 0.0;
      for (Index p = 0; p < k; ++p) {
        const double aip = op_a == Transpose::kYes ? a(p, i) : a(i, p);
        const double bpj = op_b == Transpose::kYes ? b(j, p) : b(p, j);
        sum += aip * bpj;
      }
      c(i, j) = static_cast<S>(sum);
    }
  }
}

template void matmul_reference<float>(const ConstMatrixRef<float>&, Transpose,
                                      const ConstMatrixRef<float>&, Transpose, MatrixRef<float>,
                                      Accumulate);
template void matmul_reference<double>(const ConstMatrixRef<double>&, Transpose,
                                       const ConstMatrixRef<double>&, Transpose,
                                       MatrixRef<double>, Accumulate);

}  // namespace rdip::nn
