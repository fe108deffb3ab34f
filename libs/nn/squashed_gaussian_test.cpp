#include "nn/squashed_gaussian.h"

#include <gtest/gtest.h>

#include <cmath>
#include <iostream>
#include <numbers>

#include "nn/grad_check.h"
#include "nn/testing.h"

namespace rdip::nn {
namespace {

using testing::random_matrix;

// head = [mean; log_std] with some log_std outside the clamp [-20, 2] (but not on a bound, where
// a central difference would straddle the kink).
template <class S>
Matrix<S> make_head(Rng& rng, Index a, Index batch) {
  Matrix<S> head(2 * a, batch);
  head.topRows(a) = random_matrix<S>(rng, a, batch, 0.7);
  for (Index k = 0; k < a * batch; ++k) head.bottomRows(a).data()[k] = static_cast<S>(rng.uniform(-2.5, 0.5));
  head(a + 0, 1) = S(2.7);
  head(a + 1, 2) = S(-23);
  head(1, 2) = S(0);  // a zero mean keeps u = std * eps exact when std = e^-20 (see header)
  return head;
}

// L = sum(d_action .* a) + sum(d_log_prob .* log pi). The analytic dL/dhead of
// SquashedGaussian<S> against central differences of the double instantiation (see
// mlp_test.cpp for why float is checked this way).
template <class S>
void check_head_gradient(double tolerance, const std::string& name) {
  Rng rng(31);
  const Index a = 3, batch = 5;
  const Matrix<S> head = make_head<S>(rng, a, batch);
  const Matrix<S> noise = random_matrix<S>(rng, a, batch);
  const Matrix<S> d_action = random_matrix<S>(rng, a, batch);
  const Matrix<S> d_log_prob = random_matrix<S>(rng, 1, batch, 0.5);
  SquashedGaussian<S> sg(a, batch);
  sg.forward(head, noise);
  const Matrix<S> d_head = sg.backward(d_action, d_log_prob);
  // Outside the clamp the gradient is exactly zero.
  EXPECT_EQ(d_head(a + 0, 1), S(0));
  EXPECT_EQ(d_head(a + 1, 2), S(0));

  SquashedGaussian<double> probe(a, batch);
  const Eigen::MatrixXd noise_d = noise.template cast<double>();
  const Eigen::MatrixXd da = d_action.template cast<double>(), dlp = d_log_prob.template cast<double>();
  auto loss = [&](const Eigen::VectorXd& v) {
    probe.forward(Eigen::Map<const Eigen::MatrixXd>(v.data(), 2 * a, batch), noise_d);
    return (probe.action().array() * da.array()).sum() + (probe.log_prob().array() * dlp.array()).sum();
  };
  const Index n = 2 * a * batch;
  const auto rep = check_gradient(loss, Eigen::Map<const Matrix<S>>(head.data(), n, 1).template cast<double>(),
                                  Eigen::Map<const Matrix<S>>(d_head.data(), n, 1).template cast<double>());
  std::cout << name << ": " << rep << "\n";
  ::testing::Test::RecordProperty(name, std::to_string(rep.max_rel_error));
  EXPECT_LT(rep.max_rel_error, tolerance) << rep;
}

TEST(nnSquashedGaussian, GradientCheckDouble) { check_head_gradient<double>(1e-6, "squashed_gaussian_f64"); }
TEST(nnSquashedGaussian, GradientCheckFloat) { check_head_gradient<float>(1e-4, "squashed_gaussian_f32"); }

// Independent formula: log N(u; mean, std) - log(1 - tanh(u)^2 + 1e-6), from u itself.
TEST(nnSquashedGaussian, LogProbIsTheChangeOfVariables) {
  Rng rng(32);
  const Index a = 2, batch = 6;
  const Matrix<double> head = make_head<double>(rng, a, batch);
  const Matrix<double> noise = random_matrix<double>(rng, a, batch);
  SquashedGaussian<double> sg(a, batch);
  sg.forward(head, noise);
  for (Index j = 0; j < batch; ++j) {
    double expected = 0;
    for (Index i = 0; i < a; ++i) {
      const double mean = head(i, j), log_std = std::clamp(head(a + i, j), -20.0, 2.0);
      const double sd = std::exp(log_std), u = mean + sd * noise(i, j);
      const double z = (u - mean) / sd;
      expected += -0.5 * z * z - std::log(sd * std::sqrt(2 * std::numbers::pi)) -
                  std::log(1 - std::tanh(u) * std::tanh(u) + 1e-6);
      EXPECT_NEAR(sg.action()(i, j), std::tanh(u), 1e-15);
    }
    EXPECT_NEAR(sg.log_prob()(0, j), expected, 1e-12);
  }
}

TEST(nnSquashedGaussian, SaturatedActionsStayFinite) {
  Matrix<float> head(2, 2);
  head << 30.0f, -30.0f,  // mean
      1.0f, 1.0f;         // log_std
  const Matrix<float> noise = Matrix<float>::Ones(1, 2);
  SquashedGaussian<float> sg(1, 2);
  sg.forward(head, noise);
  EXPECT_EQ(sg.action()(0, 0), 1.0f);
  EXPECT_EQ(sg.action()(0, 1), -1.0f);
  EXPECT_TRUE(sg.log_prob().allFinite());
  // log(1 - 1 + 1e-6) bounds the squash term.
  EXPECT_NEAR(sg.log_prob()(0, 0), -0.5f - 1.0f - 0.5f * std::log(2 * std::numbers::pi_v<float>) - std::log(1e-6f), 1e-4f);
  const Matrix<float> d = sg.backward(Matrix<float>::Ones(1, 2), Matrix<float>::Ones(1, 2));
  EXPECT_TRUE(d.allFinite());
}

TEST(nnSquashedGaussian, MeanActionAndBatchGrowth) {
  Matrix<double> head(4, 3);
  head << 0.1, -2, 0, 0.5, 3, 1, 7, 7, 7, 7, 7, 7;
  Matrix<double> out(2, 3);
  SquashedGaussian<double>::mean_action(head, out);
  EXPECT_NEAR(out(0, 1), std::tanh(-2.0), 1e-15);
  EXPECT_NEAR(out(1, 2), std::tanh(1.0), 1e-15);
  SquashedGaussian<double> sg(2, 1);  // grows on the first larger batch
  sg.forward(head, Matrix<double>::Zero(2, 3));
  EXPECT_EQ(sg.action().cols(), 3);
  EXPECT_EQ(sg.log_prob().cols(), 3);
}

}  // namespace
}  // namespace rdip::nn
