// Golden tests against PyTorch (tests/golden/make_nn_fixtures.py; fixtures committed under
// tests/golden/fixtures). References are float64 computed from float32 inputs: the double
// instantiation must agree to rounding (kTolDouble), the float one to float32 accuracy
// (kTolFloat). Errors are normwise: max |ours - torch| / max |torch| over a record.
#include <gtest/gtest.h>

#include <iostream>

#include "nn/adam.h"
#include "nn/golden_fixture.h"
#include "nn/mlp.h"
#include "nn/quantile_huber.h"
#include "nn/squashed_gaussian.h"
#include "nn/testing.h"

namespace rdip::nn {
namespace {

constexpr double kTolDouble = 1e-12;
constexpr double kTolFloat = 1e-5;

GoldenFixture load(const std::string& name) {
  auto fx = load_golden_fixture(std::string(RDIP_SOURCE_DIR) + "/tests/golden/fixtures/" + name);
  EXPECT_TRUE(fx.ok()) << fx.message();
  return fx.ok() ? std::move(fx).value() : GoldenFixture{};
}

template <class S>
constexpr double tol() {
  return std::is_same_v<S, double> ? kTolDouble : kTolFloat;
}

template <class S>
const char* scalar_name() {
  return std::is_same_v<S, double> ? "f64" : "f32";
}

template <class A>
void expect_close(const std::string& what, const A& ours, const Eigen::MatrixXd& torch, double tolerance) {
  ASSERT_EQ(ours.rows(), torch.rows()) << what;
  ASSERT_EQ(ours.cols(), torch.cols()) << what;
  const double err = testing::normwise_rel_error(ours, torch);
  std::cout << "  " << what << ": normwise rel error " << err << "\n";
  ::testing::Test::RecordProperty(what, std::to_string(err));
  EXPECT_LE(err, tolerance) << what;
}

template <class S>
void golden_mlp() {
  const GoldenFixture fx = load("nn_mlp.txt");
  ASSERT_TRUE(fx.has("params"));
  const Eigen::MatrixXd dims = fx.at("dims");
  MlpShape shape{static_cast<Index>(dims(0)), {}, static_cast<Index>(dims(dims.size() - 1))};
  for (Index i = 1; i + 1 < dims.size(); ++i) shape.hidden.push_back(static_cast<Index>(dims(i)));
  const Matrix<S> x = fx.at("x").cast<S>(), target = fx.at("target").cast<S>();
  Mlp<S> net(shape, x.cols());
  ASSERT_EQ(net.num_params(), fx.at("params").size());
  net.params() = fx.at("params").cast<S>();
  const std::string p = std::string("mlp_") + scalar_name<S>() + "_";

  // Forward, and dy = d/dy of loss = 0.5 * mean((y - target)^2).
  Matrix<S> y, dy;
  auto forward_loss = [&] {
    y = net.forward(x);
    dy = (y - target) / static_cast<S>(y.size());
    return 0.5 * (y - target).template cast<double>().squaredNorm() / static_cast<double>(y.size());
  };
  const double loss = forward_loss();
  expect_close(p + "y", y, fx.at("y"), tol<S>());
  EXPECT_NEAR(loss, fx.scalar("loss"), tol<S>() * std::abs(fx.scalar("loss")));
  const Matrix<S> dx = net.backward(dy, ParamGrad::kOverwrite, InputGrad::kCompute);
  expect_close(p + "grads", net.grads(), fx.at("grads"), tol<S>());
  expect_close(p + "dx", dx, fx.at("dx"), tol<S>());

  AdamOptions adam;
  adam.lr = fx.scalar("adam_lr");
  AdamState<S> state(net.num_params());
  const int steps = static_cast<int>(fx.scalar("adam_step"));
  for (int t = 1; t <= steps; ++t) {
    forward_loss();
    net.backward(dy);
    adam_step<S>(adam, state, net.params(), net.grads());
    if (t == 1) expect_close(p + "params_after_1", net.params(), fx.at("params_after_1"), tol<S>());
  }
  EXPECT_EQ(state.step, steps);
  expect_close(p + "params_after_3", net.params(), fx.at("params_after_" + std::to_string(steps)), tol<S>());
  expect_close(p + "adam_m", state.m, fx.at("adam_m"), tol<S>());
  expect_close(p + "adam_v", state.v, fx.at("adam_v"), tol<S>());
}

TEST(nnGolden, MlpDouble) { golden_mlp<double>(); }
TEST(nnGolden, MlpFloat) { golden_mlp<float>(); }

template <class S>
void golden_tanh_gaussian() {
  const GoldenFixture fx = load("nn_tanh_gaussian.txt");
  ASSERT_TRUE(fx.has("head"));
  const Matrix<S> head = fx.at("head").cast<S>(), noise = fx.at("noise").cast<S>();
  SquashedGaussian<S> sg(noise.rows(), head.cols());
  sg.forward(head, noise);
  const std::string p = std::string("tanh_gaussian_") + scalar_name<S>() + "_";
  expect_close(p + "action", sg.action(), fx.at("action"), tol<S>());
  expect_close(p + "log_prob", sg.log_prob(), fx.at("log_prob"), tol<S>());
  const Matrix<S> d_head = sg.backward(fx.at("d_action").cast<S>(), fx.at("d_log_prob").cast<S>());
  expect_close(p + "d_head", d_head, fx.at("d_head"), tol<S>());
}

TEST(nnGolden, TanhGaussianDouble) { golden_tanh_gaussian<double>(); }
TEST(nnGolden, TanhGaussianFloat) { golden_tanh_gaussian<float>(); }

template <class S>
void golden_quantile_huber() {
  const GoldenFixture fx = load("nn_quantile_huber.txt");
  ASSERT_TRUE(fx.has("pred"));
  const Matrix<S> pred = fx.at("pred").cast<S>(), target = fx.at("target").cast<S>();
  for (const std::string mode : {"mean", "sum"}) {
    // 2 critics x 5 quantiles, as the script writes.
    QuantileHuberLoss<S> loss({2, 5, mode == "sum"});
    Matrix<S> d_pred(pred.rows(), pred.cols());
    const double l = loss.evaluate(pred, target, d_pred);
    const std::string p = std::string("quantile_huber_") + scalar_name<S>() + "_" + mode + "_";
    EXPECT_NEAR(l, fx.scalar("loss_" + mode), tol<S>() * std::abs(fx.scalar("loss_" + mode))) << p;
    expect_close(p + "d_pred", d_pred, fx.at("d_pred_" + mode), tol<S>());
  }
}

TEST(nnGolden, QuantileHuberDouble) { golden_quantile_huber<double>(); }
TEST(nnGolden, QuantileHuberFloat) { golden_quantile_huber<float>(); }

}  // namespace
}  // namespace rdip::nn
