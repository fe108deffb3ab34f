#include "nn/linear.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <limits>

#include "nn/grad_check.h"
#include "nn/relu.h"
#include "nn/testing.h"

namespace rdip::nn {
namespace {

using testing::random_matrix;

// A Linear with its own buffers, for tests.
template <class S>
struct OwnedLinear {
  Vector<S> params, grads;
  Linear<S> layer;
  OwnedLinear(Index in, Index out)
      : params(Vector<S>::Zero(Linear<S>::num_params(in, out))),
        grads(Vector<S>::Zero(Linear<S>::num_params(in, out))),
        layer(in, out, params.data(), grads.data()) {}
};

void report(const std::string& what, const GradCheckReport& r) {
  std::cout << what << ": " << r << "\n";
  ::testing::Test::RecordProperty(what, std::to_string(r.max_rel_error));
}

TEST(nnLinear, ForwardIsWxPlusB) {
  Rng rng(1);
  OwnedLinear<double> l(4, 3);
  l.layer.init_pytorch_default(rng);
  const Matrix<double> x = random_matrix<double>(rng, 4, 5);
  Matrix<double> y(3, 5);
  l.layer.forward(x, y);
  const Matrix<double> expected = (l.layer.weight() * x).colwise() + l.layer.bias();
  EXPECT_LT((y - expected).cwiseAbs().maxCoeff(), 1e-14);
}

TEST(nnLinear, ParameterLayoutIsWColumnMajorThenB) {
  OwnedLinear<double> l(2, 3);
  for (Index i = 0; i < l.params.size(); ++i) l.params(i) = static_cast<double>(i);
  EXPECT_EQ(l.layer.weight()(0, 0), 0);
  EXPECT_EQ(l.layer.weight()(2, 0), 2);
  EXPECT_EQ(l.layer.weight()(0, 1), 3);
  EXPECT_EQ(l.layer.bias()(0), 6);
  EXPECT_EQ(l.layer.bias()(2), 8);
}

// Scalar loss L = sum(R .* y) of the layer output; dL/dy = R. The analytic gradients of
// Linear<S> against central differences of Linear<double> at the same point (for S = float this
// checks the float GEMM kernels; see mlp_test.cpp).
template <class S>
void check_linear_gradients(double tolerance, const std::string& name) {
  Rng rng(2);
  const Index in = 6, out = 4, batch = 5;
  OwnedLinear<S> l(in, out);
  l.layer.init_pytorch_default(rng);
  const Matrix<S> x = random_matrix<S>(rng, in, batch);
  const Matrix<S> r = random_matrix<S>(rng, out, batch);
  l.layer.backward_params(x, r);
  Matrix<S> dx(in, batch);
  l.layer.backward_input(r, dx);

  const Eigen::MatrixXd xd = x.template cast<double>(), rd = r.template cast<double>();
  auto loss = [&](const Eigen::VectorXd& params, const Eigen::MatrixXd& input) {
    Eigen::VectorXd p = params, g = p;
    Linear<double> probe(in, out, p.data(), g.data());
    Eigen::MatrixXd y(out, batch);
    probe.forward(input, y);
    return (y.array() * rd.array()).sum();
  };
  const auto params_report = check_gradient([&](const Eigen::VectorXd& p) { return loss(p, xd); },
                                            l.params.template cast<double>(),
                                            l.grads.template cast<double>());
  report(name + "_params", params_report);
  EXPECT_LT(params_report.max_rel_error, tolerance) << params_report;

  const Eigen::VectorXd pd = l.params.template cast<double>();
  const auto input_report = check_gradient(
      [&](const Eigen::VectorXd& v) {
        return loss(pd, Eigen::Map<const Eigen::MatrixXd>(v.data(), in, batch));
      },
      Eigen::Map<const Eigen::VectorXd>(xd.data(), in * batch),
      Eigen::Map<const Matrix<S>>(dx.data(), in * batch, 1).template cast<double>());
  report(name + "_input", input_report);
  EXPECT_LT(input_report.max_rel_error, tolerance) << input_report;
}

TEST(nnLinear, GradientCheckDouble) { check_linear_gradients<double>(1e-6, "linear_f64"); }
TEST(nnLinear, GradientCheckFloat) { check_linear_gradients<float>(1e-4, "linear_f32"); }

TEST(nnLinear, AccumulateAddsToTheGradient) {
  Rng rng(3);
  OwnedLinear<double> l(3, 2);
  l.layer.init_pytorch_default(rng);
  const Matrix<double> x = random_matrix<double>(rng, 3, 4), dy = random_matrix<double>(rng, 2, 4);
  l.layer.backward_params(x, dy);
  const Vector<double> once = l.grads;
  l.layer.backward_params(x, dy, Accumulate::kYes);
  EXPECT_LT((l.grads - 2 * once).cwiseAbs().maxCoeff(), 1e-14);
  l.layer.backward_params(x, dy, Accumulate::kNo);
  EXPECT_LT((l.grads - once).cwiseAbs().maxCoeff(), 1e-14);
}

// PyTorch's nn.Linear default: U(-1/sqrt(in), 1/sqrt(in)) for W and b.
TEST(nnLinear, InitIsPyTorchsUniformAndSeeded) {
  const Index in = 64, out = 200;
  OwnedLinear<float> a(in, out), b(in, out), c(in, out);
  Rng r1(9), r2(9), r3(10);
  a.layer.init_pytorch_default(r1);
  b.layer.init_pytorch_default(r2);
  c.layer.init_pytorch_default(r3);
  EXPECT_EQ(a.params, b.params);
  EXPECT_NE(a.params, c.params);
  const double bound = 1.0 / std::sqrt(static_cast<double>(in));
  const Eigen::VectorXd p = a.params.cast<double>();
  EXPECT_LE(p.cwiseAbs().maxCoeff(), bound);
  // Mean 0 and variance bound^2 / 3, within 5 standard errors (n = 13000).
  const double n = static_cast<double>(p.size());
  const double var = bound * bound / 3;
  EXPECT_NEAR(p.mean(), 0.0, 5 * std::sqrt(var / n));
  EXPECT_NEAR((p.array() - p.mean()).square().mean(), var, 5 * var * std::sqrt(0.8 / n));
  EXPECT_GT(p.maxCoeff(), 0.99 * bound);
  EXPECT_LT(p.minCoeff(), -0.99 * bound);
}

TEST(nnRelu, ForwardAndMask) {
  Matrix<float> z(2, 3);
  z << -1, 0, 2, 3, -0.5f, 1e-30f;
  relu_forward<float>(z);
  Matrix<float> expected(2, 3);
  expected << 0, 0, 2, 3, 0, 1e-30f;
  EXPECT_EQ(z, expected);
  Matrix<float> dy = Matrix<float>::Constant(2, 3, 5.0f);
  relu_backward<float>(z, dy);
  Matrix<float> expected_dy(2, 3);
  expected_dy << 0, 0, 5, 5, 0, 5;  // gradient 0 at z = 0, as PyTorch's
  EXPECT_EQ(dy, expected_dy);
}

TEST(nnRelu, NanPropagatesAndStridedViewsWork) {
  Matrix<float> big = Matrix<float>::Constant(4, 3, -1.0f);
  big(1, 1) = std::numeric_limits<float>::quiet_NaN();
  big(2, 1) = 2.0f;
  relu_forward<float>(big.block(1, 0, 2, 3));  // outer stride 4
  EXPECT_TRUE(std::isnan(big(1, 1)));
  EXPECT_EQ(big(2, 1), 2.0f);
  EXPECT_EQ(big(1, 0), 0.0f);
  EXPECT_EQ(big(0, 0), -1.0f);  // outside the block
  EXPECT_EQ(big(3, 2), -1.0f);
}

TEST(nnRelu, GradientCheckDouble) {
  Rng rng(4);
  const Matrix<double> z0 = random_matrix<double>(rng, 5, 6);
  const Matrix<double> r = random_matrix<double>(rng, 5, 6);
  auto loss = [&](const Eigen::VectorXd& v) {
    Matrix<double> z = Eigen::Map<const Eigen::MatrixXd>(v.data(), 5, 6);
    relu_forward<double>(z);
    return (z.array() * r.array()).sum();
  };
  Matrix<double> y = z0;
  relu_forward<double>(y);
  Matrix<double> dz = r;
  relu_backward<double>(y, dz);
  const auto rep = check_gradient(loss, Eigen::Map<const Eigen::VectorXd>(z0.data(), 30),
                                  Eigen::Map<const Eigen::VectorXd>(dz.data(), 30));
  report("relu_f64", rep);
  EXPECT_LT(rep.max_rel_error, 1e-8) << rep;
}

}  // namespace
}  // namespace rdip::nn
