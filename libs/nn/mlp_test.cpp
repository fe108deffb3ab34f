#include "nn/mlp.h"

#include <gtest/gtest.h>

#include <iostream>
#include <sstream>

#include "nn/grad_check.h"
#include "nn/testing.h"

namespace rdip::nn {
namespace {

using testing::random_matrix;

const MlpShape kSmall{5, {8, 6}, 3};

void report(const std::string& what, const GradCheckReport& r) {
  std::cout << what << ": " << r << "\n";
  ::testing::Test::RecordProperty(what, std::to_string(r.max_rel_error));
}

TEST(nnMlp, ShapeValidation) {
  EXPECT_TRUE(kSmall.validate().ok());
  EXPECT_TRUE((MlpShape{3, {}, 2}).validate().ok());  // a single Linear
  const Status s = MlpShape{0, {4, -1}, 2}.validate();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("input = 0"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("hidden[1] = -1"), std::string::npos) << s.message();
  EXPECT_EQ(kSmall.num_params(), 5 * 8 + 8 + 8 * 6 + 6 + 6 * 3 + 3);
}

TEST(nnMlp, LayersViewTheContiguousBuffers) {
  Mlp<float> net(kSmall, 4);
  ASSERT_EQ(net.num_layers(), 3);
  EXPECT_EQ(net.layer(0).weight().data(), net.params().data());
  EXPECT_EQ(net.layer(1).weight().data(), net.params().data() + 5 * 8 + 8);
  EXPECT_EQ(net.layer(2).bias().data() + 3, net.params().data() + net.num_params());
  EXPECT_EQ(net.layer(2).weight_grad().data(), net.grads().data() + 5 * 8 + 8 + 8 * 6 + 6);
}

// Loss L = sum(R .* y). Checks the analytic d/dparams and d/dx of Mlp<S> against central
// differences of the same loss evaluated by Mlp<double> at the same point: for S = double the
// classic check; for S = float it checks the float code path (float GEMM kernels) without the
// noise and ReLU-kink crossings of differencing in float.
template <class S>
void check_mlp_gradients(double tolerance, const std::string& name) {
  Rng rng(21);
  const Index batch = 4;
  Mlp<S> net(kSmall, batch);
  net.init_pytorch_default(rng);
  const Matrix<S> x = random_matrix<S>(rng, kSmall.input, batch);
  const Matrix<S> r = random_matrix<S>(rng, kSmall.output, batch);
  net.forward(x);
  const Matrix<S> dx = net.backward(r, ParamGrad::kOverwrite, InputGrad::kCompute);
  const Vector<S> grads = net.grads();

  Mlp<double> probe(kSmall, batch);
  const Eigen::MatrixXd xd = x.template cast<double>(), rd = r.template cast<double>();
  auto loss = [&](const Eigen::MatrixXd& input) {
    return (probe.forward(input).array() * rd.array()).sum();
  };
  const auto params_report = check_gradient(
      [&](const Eigen::VectorXd& p) {
        probe.params() = p;
        return loss(xd);
      },
      net.params().template cast<double>(), grads.template cast<double>());
  report(name + "_params", params_report);
  EXPECT_LT(params_report.max_rel_error, tolerance) << params_report;

  probe.params() = net.params().template cast<double>();
  const Index n = kSmall.input * batch;
  const auto input_report = check_gradient(
      [&](const Eigen::VectorXd& v) {
        return loss(Eigen::Map<const Eigen::MatrixXd>(v.data(), kSmall.input, batch));
      },
      Eigen::Map<const Eigen::VectorXd>(xd.data(), n),
      Eigen::Map<const Matrix<S>>(dx.data(), n, 1).template cast<double>());
  report(name + "_input", input_report);
  EXPECT_LT(input_report.max_rel_error, tolerance) << input_report;
}

TEST(nnMlp, GradientCheckDouble) { check_mlp_gradients<double>(1e-6, "mlp_f64"); }
TEST(nnMlp, GradientCheckFloat) { check_mlp_gradients<float>(1e-4, "mlp_f32"); }

TEST(nnMlp, ParamGradAndInputGradModes) {
  Rng rng(5);
  Mlp<double> net(kSmall, 6);
  net.init_pytorch_default(rng);
  const Matrix<double> x = random_matrix<double>(rng, 5, 6), dy = random_matrix<double>(rng, 3, 6);
  net.forward(x);
  const Matrix<double> dx = net.backward(dy, ParamGrad::kOverwrite, InputGrad::kCompute);
  const Vector<double> g = net.grads();

  EXPECT_EQ(net.backward(dy).size(), 0);  // no input gradient asked for
  EXPECT_EQ(net.grads(), g);
  net.backward(dy, ParamGrad::kAccumulate);
  EXPECT_LT((net.grads() - 2 * g).cwiseAbs().maxCoeff(), 1e-12);
  const Vector<double> before = net.grads();
  const Matrix<double> dx_only = net.backward(dy, ParamGrad::kSkip, InputGrad::kCompute);
  EXPECT_EQ(net.grads(), before);
  EXPECT_LT((dx_only - dx).cwiseAbs().maxCoeff(), 1e-14);
  net.zero_grads();
  EXPECT_EQ(net.grads().cwiseAbs().maxCoeff(), 0.0);
}

TEST(nnMlp, SmallerBatchesReuseTheWorkspaceAndLargerOnesGrowIt) {
  Rng rng(6);
  Mlp<float> net(kSmall, 8);
  net.init_pytorch_default(rng);
  const Matrix<float> x = random_matrix<float>(rng, 5, 8);
  const Matrix<float> full = net.forward(x);
  const float* buffer = net.forward(x.leftCols(3)).data();
  EXPECT_EQ(net.workspace().capacity(), 8);
  EXPECT_EQ(net.workspace().batch(), 3);
  // Equal up to rounding: Eigen picks its product kernel by size, so the sums may be ordered
  // differently.
  EXPECT_LT(testing::normwise_rel_error(net.forward(x.leftCols(3)), full.leftCols(3)), 1e-6);
  EXPECT_EQ(net.forward(x.leftCols(3)).data(), buffer);

  const Matrix<float> x_big = random_matrix<float>(rng, 5, 20);
  const Matrix<float> y_big = net.forward(x_big);
  EXPECT_EQ(net.workspace().capacity(), 20);
  EXPECT_LT(testing::normwise_rel_error(net.forward(x_big.leftCols(8)), y_big.leftCols(8)), 1e-6);
}

TEST(nnMlp, SeparateWorkspacesKeepTheirActivations) {
  Rng rng(7);
  Mlp<double> net(kSmall, 4);
  net.init_pytorch_default(rng);
  const Matrix<double> x1 = random_matrix<double>(rng, 5, 4), x2 = random_matrix<double>(rng, 5, 2);
  const Matrix<double> dy = random_matrix<double>(rng, 3, 4);
  net.forward(x1);
  const Matrix<double> dx_ref = net.backward(dy, ParamGrad::kOverwrite, InputGrad::kCompute);
  const Vector<double> g_ref = net.grads();

  MlpWorkspace<double> other(kSmall, 2);
  net.forward(x1);
  const Matrix<double> y2 = net.forward(x2, other);  // must not disturb the default workspace
  EXPECT_EQ(y2.cols(), 2);
  const Matrix<double> dx = net.backward(dy, ParamGrad::kOverwrite, InputGrad::kCompute);
  EXPECT_EQ(dx, dx_ref);
  EXPECT_EQ(net.grads(), g_ref);
}

TEST(nnMlp, CopiesAndMovesRebindTheirLayers) {
  Rng rng(8);
  Mlp<float> a(kSmall, 2);
  a.init_pytorch_default(rng);
  Mlp<float> b = a;
  b.params().setZero();
  EXPECT_NE(a.params().cwiseAbs().maxCoeff(), 0.0f);
  EXPECT_EQ(b.layer(1).weight().data(), b.params().data() + 5 * 8 + 8);
  Mlp<float> c = std::move(a);
  EXPECT_EQ(c.layer(0).weight().data(), c.params().data());
  EXPECT_NE(c.params().cwiseAbs().maxCoeff(), 0.0f);
  const Matrix<float> x = Matrix<float>::Ones(5, 2);
  EXPECT_EQ(Matrix<float>(b.forward(x)), Matrix<float>::Zero(3, 2));
}

TEST(nnMlp, FloatAgreesWithDouble) {
  Rng rng(9);
  const MlpShape shape{14, {256, 256}, 25};
  Mlp<double> d(shape, 32);
  d.init_pytorch_default(rng);
  Mlp<float> f(shape, 32);
  f.params() = d.params().cast<float>();
  const Matrix<double> x = random_matrix<double>(rng, 14, 32);
  const Matrix<double> yd = d.forward(x);
  const Matrix<float> yf = f.forward(x.cast<float>());
  EXPECT_LT(testing::normwise_rel_error(yf, yd), 1e-5);
  const Matrix<double> dy = random_matrix<double>(rng, 25, 32);
  const Matrix<double> dxd = d.backward(dy, ParamGrad::kOverwrite, InputGrad::kCompute);
  const Matrix<float> dxf = f.backward(dy.cast<float>(), ParamGrad::kOverwrite, InputGrad::kCompute);
  EXPECT_LT(testing::normwise_rel_error(dxf, dxd), 1e-5);
  EXPECT_LT(testing::normwise_rel_error(f.grads(), d.grads()), 1e-5);
}

TEST(nnMlp, SaveLoadRoundTripAndWrongShapeIsAnError) {
  Rng rng(10);
  Mlp<float> a(kSmall, 2), b(kSmall, 2);
  a.init_pytorch_default(rng);
  std::stringstream ss;
  ASSERT_TRUE(a.save_params(ss, "critic0").ok());
  const std::string bytes = ss.str();
  ASSERT_TRUE(b.load_params(ss, "critic0").ok());
  EXPECT_EQ(a.params(), b.params());

  Mlp<float> other(MlpShape{5, {8, 7}, 3}, 2);
  std::stringstream s2(bytes);
  const Status wrong = other.load_params(s2, "critic0");
  ASSERT_FALSE(wrong.ok());
  EXPECT_NE(wrong.message().find("[5,8,6,3]"), std::string::npos) << wrong.message();
  EXPECT_EQ(other.params().cwiseAbs().maxCoeff(), 0.0f);

  std::stringstream s3(bytes);
  const Status wrong_name = b.load_params(s3, "critic1");
  EXPECT_FALSE(wrong_name.ok());
  std::stringstream s4(bytes.substr(0, bytes.size() - 10));
  b.params().setZero();
  EXPECT_FALSE(b.load_params(s4, "critic0").ok());
  EXPECT_EQ(b.params().cwiseAbs().maxCoeff(), 0.0f);
}

}  // namespace
}  // namespace rdip::nn
