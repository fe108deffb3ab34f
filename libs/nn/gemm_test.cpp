#include "nn/gemm.h"

#include <gtest/gtest.h>

#include <cfloat>
#include <tuple>
#include <vector>

#include "nn/testing.h"

namespace rdip::nn {
namespace {

using testing::random_matrix;

struct Shape {
  Index m, n, k;
};

// The shapes of our MLPs (batch 256: forward, dX and dW products; batch 1: inference) and
// awkward small ones that take Eigen's coefficient-based and remainder paths.
const std::vector<Shape> kShapes = {{1, 1, 1},     {3, 5, 2},      {17, 9, 33},  {48, 4, 7},
                                    {256, 256, 14}, {14, 256, 256}, {256, 14, 256},
                                    {256, 256, 256}, {25, 256, 256}, {256, 1, 256},
                                    {1, 256, 256},  {512, 48, 512}, {100, 37, 300}};

// Checks c against the double-accumulated reference within the float rounding bound
// k * eps * (|op(a)| |op(b)|)_ij (with a small safety factor).
void expect_matches_reference(Transpose ta, Transpose tb, const Shape& s, Accumulate acc, Rng& rng) {
  const Matrix<float> a = ta == Transpose::kYes ? random_matrix<float>(rng, s.k, s.m)
                                                : random_matrix<float>(rng, s.m, s.k);
  const Matrix<float> b = tb == Transpose::kYes ? random_matrix<float>(rng, s.n, s.k)
                                                : random_matrix<float>(rng, s.k, s.n);
  const Matrix<float> c0 = random_matrix<float>(rng, s.m, s.n);
  Matrix<float> c = c0, ref = c0;
  matmul<float>(a, ta, b, tb, c, acc);
  matmul_reference<float>(a, ta, b, tb, ref, acc);
  Matrix<float> bound(s.m, s.n);
  const Matrix<float> abs_a = a.cwiseAbs(), abs_b = b.cwiseAbs();
  matmul_reference<float>(abs_a, ta, abs_b, tb, bound, Accumulate::kNo);
  if (acc == Accumulate::kYes) bound += c0.cwiseAbs();
  const float factor = 2.0f * static_cast<float>(s.k + 1) * FLT_EPSILON;
  for (Index j = 0; j < s.n; ++j) {
    for (Index i = 0; i < s.m; ++i) {
      ASSERT_LE(std::abs(c(i, j) - ref(i, j)), factor * bound(i, j) + 1e-30f)
          << "m,n,k = " << s.m << "," << s.n << "," << s.k << " at (" << i << "," << j << ")";
    }
  }
}

TEST(nnGemm, EveryRunnableKernelMatchesTheReference) {
  const GemmKernel before = active_gemm_kernel();
  int runnable = 0;
  for (const auto& info : gemm_kernels()) {
    if (!info.runnable) {
      std::cout << "skipping " << info.name << " (not supported here)\n";
      continue;
    }
    ++runnable;
    ASSERT_TRUE(use_gemm_kernel(info.kernel).ok());
    SCOPED_TRACE(info.name);
    Rng rng(17);
    for (const auto& s : kShapes) {
      for (auto ta : {Transpose::kNo, Transpose::kYes}) {
        for (auto tb : {Transpose::kNo, Transpose::kYes}) {
          expect_matches_reference(ta, tb, s, Accumulate::kNo, rng);
          // The reference is a naive loop: accumulate only on the shapes it does quickly.
          if (s.m * s.n * s.k <= 256 * 256 * 256) expect_matches_reference(ta, tb, s, Accumulate::kYes, rng);
        }
      }
    }
  }
  EXPECT_GE(runnable, 1);
  ASSERT_TRUE(use_gemm_kernel(before).ok());
}

TEST(nnGemm, DoubleMatchesTheReference) {
  Rng rng(3);
  for (const auto& s : kShapes) {
    const Matrix<double> a = random_matrix<double>(rng, s.k, s.m);
    const Matrix<double> b = random_matrix<double>(rng, s.k, s.n);
    Matrix<double> c(s.m, s.n), ref(s.m, s.n);
    matmul<double>(a, Transpose::kYes, b, Transpose::kNo, c);
    matmul_reference<double>(a, Transpose::kYes, b, Transpose::kNo, ref);
    EXPECT_LT(testing::normwise_rel_error(c, ref), 1e-13);
  }
}

TEST(nnGemm, StridedViewsUseTheirLeadingDimension) {
  Rng rng(5);
  const Matrix<float> big_a = random_matrix<float>(rng, 40, 30);
  const Matrix<float> big_b = random_matrix<float>(rng, 50, 20);
  Matrix<float> big_c = Matrix<float>::Zero(60, 25);
  const auto a = big_a.block(3, 2, 21, 17);  // 21 x 17, leading dimension 40
  const auto b = big_b.block(5, 1, 17, 11);
  matmul<float>(a, Transpose::kNo, b, Transpose::kNo, big_c.block(7, 4, 21, 11));
  Matrix<float> ref(21, 11);
  matmul_reference<float>(Matrix<float>(a), Transpose::kNo, Matrix<float>(b), Transpose::kNo, ref);
  EXPECT_LT(testing::normwise_rel_error(big_c.block(7, 4, 21, 11), ref), 1e-5);
  // Nothing outside the block was written.
  Matrix<float> outside = big_c;
  outside.block(7, 4, 21, 11).setZero();
  EXPECT_EQ(outside.cwiseAbs().maxCoeff(), 0.0f);
}

TEST(nnGemm, KernelSelection) {
  const auto kernels = gemm_kernels();
  ASSERT_FALSE(kernels.empty());
  EXPECT_EQ(kernels.front().kernel, GemmKernel::kBuild);
  EXPECT_TRUE(kernels.front().runnable);
  std::cout << "active float GEMM: " << gemm_kernel_name(active_gemm_kernel()) << "\n";
  ::testing::Test::RecordProperty("active_gemm_kernel", gemm_kernel_name(active_gemm_kernel()));
  // The widest runnable kernel is the default.
  GemmKernel widest = GemmKernel::kBuild;
  for (const auto& k : kernels) {
    if (k.runnable) widest = k.kernel;
  }
  EXPECT_EQ(active_gemm_kernel(), widest);
  for (const auto& k : kernels) {
    if (!k.runnable) {
      const Status s = use_gemm_kernel(k.kernel);
      EXPECT_FALSE(s.ok());
      EXPECT_NE(s.message().find("cannot run"), std::string::npos) << s.message();
      EXPECT_EQ(active_gemm_kernel(), widest);
    }
  }
}

}  // namespace
}  // namespace rdip::nn
