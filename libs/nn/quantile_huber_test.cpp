#include "nn/quantile_huber.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <iostream>
#include <vector>

#include "nn/grad_check.h"
#include "nn/testing.h"

namespace rdip::nn {
namespace {

using testing::random_matrix;

template <class S>
Matrix<S> sorted_targets(Rng& rng, Index k, Index batch, double scale) {
  Matrix<S> t = random_matrix<S>(rng, k, batch, scale);
  for (Index b = 0; b < batch; ++b) std::sort(t.col(b).data(), t.col(b).data() + k);
  return t;
}

// TQC's default sizes: 2 critics x 25 quantiles, 2 x 23 targets after dropping 2 per net.
TEST(nnQuantileHuber, FastKernelMatchesTheReference) {
  Rng rng(41);
  for (bool sum_over : {false, true}) {
    const QuantileHuberOptions o{2, 25, sum_over};
    const Index batch = 32, k = 46;
    const Matrix<float> pred = random_matrix<float>(rng, 50, batch, 2.0);
    const Matrix<float> target = sorted_targets<float>(rng, k, batch, 2.0);
    QuantileHuberLoss<float> loss(o);
    Matrix<float> d_pred(50, batch);
    const double l = loss.evaluate(pred, target, d_pred);
    Matrix<double> d_ref;
    const double l_ref = QuantileHuberLoss<float>::reference(o, pred, target, &d_ref);
    EXPECT_NEAR(l, l_ref, 1e-6 * std::abs(l_ref));
    EXPECT_LT(testing::normwise_rel_error(d_pred, d_ref), 1e-5);
    EXPECT_DOUBLE_EQ(loss.evaluate(pred, target), l);
  }
}

TEST(nnQuantileHuber, GradientCheckDouble) {
  Rng rng(42);
  const QuantileHuberOptions o{2, 4, false};
  const Index batch = 3, k = 6, rows = 8;
  const Matrix<double> pred = random_matrix<double>(rng, rows, batch, 1.5);
  const Matrix<double> target = sorted_targets<double>(rng, k, batch, 1.5);
  QuantileHuberLoss<double> loss(o);
  Matrix<double> d_pred(rows, batch);
  loss.evaluate(pred, target, d_pred);
  auto f = [&](const Eigen::VectorXd& v) {
    return loss.evaluate(Eigen::Map<const Eigen::MatrixXd>(v.data(), rows, batch), target);
  };
  const auto rep = check_gradient(f, Eigen::Map<const Eigen::VectorXd>(pred.data(), rows * batch),
                                  Eigen::Map<const Eigen::VectorXd>(d_pred.data(), rows * batch));
  std::cout << "quantile_huber_f64: " << rep << "\n";
  ::testing::Test::RecordProperty("quantile_huber_f64", std::to_string(rep.max_rel_error));
  EXPECT_LT(rep.max_rel_error, 1e-6) << rep;
}

TEST(nnQuantileHuber, SumOverQuantilesIsMTimesTheMean) {
  Rng rng(43);
  const Matrix<double> pred = random_matrix<double>(rng, 10, 4);
  const Matrix<double> target = sorted_targets<double>(rng, 7, 4, 1.0);
  QuantileHuberLoss<double> mean_loss({2, 5, false}), sum_loss({2, 5, true});
  Matrix<double> g_mean(10, 4), g_sum(10, 4);
  EXPECT_NEAR(sum_loss.evaluate(pred, target, g_sum), 5 * mean_loss.evaluate(pred, target, g_mean), 1e-12);
  EXPECT_LT((g_sum - 5 * g_mean).cwiseAbs().maxCoeff(), 1e-14);
}

TEST(nnQuantileHuber, ZeroWhenEveryTargetEqualsThePrediction) {
  QuantileHuberLoss<float> loss({1, 1, false});
  const Matrix<float> pred = Matrix<float>::Constant(1, 3, 0.7f);
  const Matrix<float> target = Matrix<float>::Constant(5, 3, 0.7f);
  Matrix<float> d(1, 3);
  EXPECT_EQ(loss.evaluate(pred, target, d), 0.0);
  EXPECT_EQ(d.cwiseAbs().maxCoeff(), 0.0f);
}

// Property of the loss: gradient descent drives quantile i of each critic to (near) the
// tau_i-quantile of the targets. With kappa = 1 and targets spread over [0, 100] the Huber
// zone shifts the minimiser by less than 1.
TEST(nnQuantileHuber, MinimiserIsTheTauQuantileOfTheTargets) {
  Rng rng(44);
  const Index m = 4, k = 2000;
  Matrix<double> target(k, 1);
  for (Index j = 0; j < k; ++j) target(j, 0) = rng.uniform(0.0, 100.0);
  std::sort(target.data(), target.data() + k);
  QuantileHuberLoss<double> loss({2, m, false});
  Matrix<double> pred = Matrix<double>::Constant(2 * m, 1, 50.0), d(2 * m, 1);
  for (int it = 0; it < 4000; ++it) {
    loss.evaluate(pred, target, d);
    pred -= 2.0 * static_cast<double>(2 * m) * d;  // undo the 1/(N M) of the mean
  }
  for (Index r = 0; r < 2 * m; ++r) {
    const double tau = (static_cast<double>(r % m) + 0.5) / static_cast<double>(m);
    const double empirical = target(static_cast<Index>(tau * k), 0);
    EXPECT_NEAR(pred(r, 0), empirical, 1.0) << "row " << r << " tau " << tau;
  }
}

// Prioritized replay: the per-column weighted loss, its gradient and each column's mean |delta|.
TEST(nnQuantileHuber, WeightedFastKernelMatchesTheReference) {
  Rng rng(45);
  const QuantileHuberOptions o{1, 25, false};  // as TQC calls it: one critic at a time
  const Index batch = 32, k = 46;
  const Matrix<float> pred = random_matrix<float>(rng, 25, batch, 2.0);
  const Matrix<float> target = sorted_targets<float>(rng, k, batch, 2.0);
  std::vector<float> w(batch);
  for (auto& x : w) x = static_cast<float>(rng.uniform(0.05, 1.0));
  QuantileHuberLoss<float> loss(o);
  Matrix<float> d_pred(25, batch);
  std::vector<float> abs_delta(batch);
  const double l = loss.evaluate_weighted(pred, target, w.data(), d_pred, abs_delta.data());
  Matrix<double> d_ref;
  Vector<double> abs_ref;
  const double l_ref = QuantileHuberLoss<float>::reference(o, pred, target, &d_ref, w.data(), &abs_ref);
  EXPECT_NEAR(l, l_ref, 1e-6 * std::abs(l_ref));
  EXPECT_LT(testing::normwise_rel_error(d_pred, d_ref), 1e-5);
  for (Index b = 0; b < batch; ++b) EXPECT_NEAR(abs_delta[b], abs_ref(b), 1e-5 * abs_ref(b)) << b;
  // Mean |delta| by hand for one column.
  double sum = 0;
  for (Index r = 0; r < 25; ++r)
    for (Index j = 0; j < k; ++j) sum += std::abs(static_cast<double>(target(j, 3)) - pred(r, 3));
  EXPECT_NEAR(abs_delta[3], sum / (25.0 * k), 1e-5 * abs_delta[3]);
  // And the reference can tell the weights apply: unweighted differs.
  EXPECT_GT(std::abs(QuantileHuberLoss<float>::reference(o, pred, target, nullptr) - l_ref), 1e-3 * l_ref);
}

// Weights of exactly 1 (or none) give evaluate()'s loss and gradient bit for bit, with or
// without the |delta| output: the uniform-replay path is unchanged.
TEST(nnQuantileHuber, WeightsOfOneAreTheUnweightedLossBitForBit) {
  Rng rng(46);
  const QuantileHuberOptions o{2, 25, false};
  const Index batch = 16, k = 46;
  const Matrix<float> pred = random_matrix<float>(rng, 50, batch, 2.0);
  const Matrix<float> target = sorted_targets<float>(rng, k, batch, 2.0);
  QuantileHuberLoss<float> loss(o);
  Matrix<float> d_plain(50, batch), d_ones(50, batch), d_null(50, batch);
  const std::vector<float> ones(batch, 1.0f);
  std::vector<float> abs_delta(batch);
  const double l_plain = loss.evaluate(pred, target, d_plain);
  EXPECT_EQ(loss.evaluate_weighted(pred, target, ones.data(), d_ones, abs_delta.data()), l_plain);
  EXPECT_EQ(loss.evaluate_weighted(pred, target, nullptr, d_null, nullptr), l_plain);
  EXPECT_TRUE(d_ones == d_plain);
  EXPECT_TRUE(d_null == d_plain);
}

TEST(nnQuantileHuber, WeightedGradientCheckDouble) {
  Rng rng(47);
  const QuantileHuberOptions o{2, 4, false};
  const Index batch = 3, k = 6, rows = 8;
  const Matrix<double> pred = random_matrix<double>(rng, rows, batch, 1.5);
  const Matrix<double> target = sorted_targets<double>(rng, k, batch, 1.5);
  const double w[3] = {0.2, 1.0, 0.65};
  QuantileHuberLoss<double> loss(o);
  Matrix<double> d_pred(rows, batch);
  double abs_delta[3];
  loss.evaluate_weighted(pred, target, w, d_pred, abs_delta);
  Matrix<double> scratch(rows, batch);
  auto f = [&](const Eigen::VectorXd& v) {
    return loss.evaluate_weighted(Eigen::Map<const Eigen::MatrixXd>(v.data(), rows, batch), target, w, scratch, nullptr);
  };
  const auto rep = check_gradient(f, Eigen::Map<const Eigen::VectorXd>(pred.data(), rows * batch),
                                  Eigen::Map<const Eigen::VectorXd>(d_pred.data(), rows * batch));
  std::cout << "quantile_huber_weighted_f64: " << rep << "\n";
  ::testing::Test::RecordProperty("quantile_huber_weighted_f64", std::to_string(rep.max_rel_error));
  EXPECT_LT(rep.max_rel_error, 1e-6) << rep;
}

}  // namespace
}  // namespace rdip::nn
