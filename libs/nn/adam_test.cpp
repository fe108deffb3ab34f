#include "nn/adam.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <sstream>

#include "nn/polyak.h"
#include "nn/testing.h"

namespace rdip::nn {
namespace {

using testing::random_matrix;

// Algorithm 1 of Kingma & Ba with PyTorch's placement of eps, written out plainly in double.
void reference_adam(const AdamOptions& o, int steps, const Eigen::VectorXd& p0,
                    const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& grad,
                    Eigen::VectorXd& p, Eigen::VectorXd& m, Eigen::VectorXd& v) {
  p = p0;
  m = Eigen::VectorXd::Zero(p0.size());
  v = m;
  for (int t = 1; t <= steps; ++t) {
    const Eigen::VectorXd g = grad(p);
    for (Eigen::Index i = 0; i < p.size(); ++i) {
      m(i) = o.beta1 * m(i) + (1 - o.beta1) * g(i);
      v(i) = o.beta2 * v(i) + (1 - o.beta2) * g(i) * g(i);
      const double m_hat = m(i) / (1 - std::pow(o.beta1, t));
      const double v_hat_sqrt = std::sqrt(v(i)) / std::sqrt(1 - std::pow(o.beta2, t));
      p(i) -= o.lr * m_hat / (v_hat_sqrt + o.eps);
    }
  }
}

// Gradient of a quadratic with a per-coordinate curvature, so that steps differ.
Eigen::VectorXd quadratic_grad(const Eigen::VectorXd& p) {
  Eigen::VectorXd g(p.size());
  for (Eigen::Index i = 0; i < p.size(); ++i) g(i) = (1.0 + static_cast<double>(i % 5)) * (p(i) - 0.3);
  return g;
}

template <class S>
void run_adam(const AdamOptions& o, int steps, AdamState<S>& state, Vector<S>& p) {
  for (int t = 0; t < steps; ++t) {
    const Vector<S> g = quadratic_grad(p.template cast<double>()).template cast<S>();
    adam_step<S>(o, state, p, g);
  }
}

TEST(nnAdam, MatchesTheAlgorithmForManySteps) {
  Rng rng(1);
  const Eigen::VectorXd p0 = random_matrix<double>(rng, 37, 1);
  AdamOptions o;
  o.lr = 1e-2;
  Eigen::VectorXd p, m, v;
  reference_adam(o, 50, p0, quadratic_grad, p, m, v);

  AdamState<double> sd(37);
  Vector<double> pd = p0;
  run_adam(o, 50, sd, pd);
  EXPECT_EQ(sd.step, 50);
  EXPECT_LT((pd - p).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LT((sd.m - m).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LT((sd.v - v).cwiseAbs().maxCoeff(), 1e-14);

  AdamState<float> sf(37);
  Vector<float> pf = p0.cast<float>();
  run_adam(o, 50, sf, pf);
  EXPECT_LT((pf.cast<double>() - p).cwiseAbs().maxCoeff(), 1e-5);
}

TEST(nnAdam, FirstStepMovesEveryParameterByLrAgainstTheGradientSign) {
  AdamOptions o;
  o.lr = 1e-3;
  AdamState<float> s(4);
  Vector<float> p = Vector<float>::Zero(4);
  Vector<float> g(4);
  g << 3.0f, -0.5f, 1e-3f, 0.0f;
  adam_step<float>(o, s, p, g);
  EXPECT_NEAR(p(0), -1e-3f, 1e-9f);
  EXPECT_NEAR(p(1), 1e-3f, 1e-9f);
  EXPECT_NEAR(p(2), -1e-3f * (1e-3f / (1e-3f + 1e-8f)), 1e-9f);
  EXPECT_EQ(p(3), 0.0f);
}

TEST(nnAdam, OptionsValidation) {
  EXPECT_TRUE(AdamOptions{}.validate().ok());
  AdamOptions bad;
  bad.lr = -1;
  bad.beta2 = 1.0;
  const Status s = bad.validate();
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("lr"), std::string::npos);
  EXPECT_NE(s.message().find("beta2"), std::string::npos);
  EXPECT_EQ(s.message().find("beta1"), std::string::npos);
}

TEST(nnAdam, SavedStateResumesExactly) {
  Rng rng(2);
  const Vector<float> p0 = random_matrix<float>(rng, 20, 1);
  AdamOptions o;
  o.lr = 1e-2;
  AdamState<float> straight(20);
  Vector<float> p_straight = p0;
  run_adam(o, 10, straight, p_straight);

  AdamState<float> first(20);
  Vector<float> p = p0;
  run_adam(o, 4, first, p);
  std::stringstream ss;
  ASSERT_TRUE(save_adam_state(ss, first, "actor_adam").ok());
  AdamState<float> resumed(20);
  ASSERT_TRUE(load_adam_state(ss, resumed, "actor_adam").ok());
  EXPECT_EQ(resumed.step, 4);
  run_adam(o, 6, resumed, p);
  EXPECT_EQ(p, p_straight);
  EXPECT_EQ(resumed.m, straight.m);
  EXPECT_EQ(resumed.v, straight.v);
}

TEST(nnAdam, LoadingAStateOfTheWrongSizeIsAnError) {
  AdamState<float> s(8);
  s.step = 3;
  s.m.setConstant(1.0f);
  std::stringstream ss;
  ASSERT_TRUE(save_adam_state(ss, s).ok());
  AdamState<float> other(9);
  const Status st = load_adam_state(ss, other);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("holds 8 values, expected 9"), std::string::npos) << st.message();
  EXPECT_EQ(other.step, 0);
  EXPECT_EQ(other.m.cwiseAbs().maxCoeff(), 0.0f);

  std::stringstream wrong_type;
  AdamState<double> d(8);
  ASSERT_TRUE(save_adam_state(wrong_type, d).ok());
  EXPECT_FALSE(load_adam_state(wrong_type, s).ok());
}

TEST(nnPolyak, AveragesCopiesAndKeeps) {
  Vector<float> target(3), source(3);
  target << 1.0f, 2.0f, 3.0f;
  source << -1.0f, 0.0f, 5.0f;
  Vector<float> t = target;
  polyak_update<float>(t, source, 0.0);
  EXPECT_EQ(t, target);
  polyak_update<float>(t, source, 1.0);
  EXPECT_EQ(t, source);
  t = target;
  polyak_update<float>(t, source, 0.005);
  for (int i = 0; i < 3; ++i) {
    EXPECT_FLOAT_EQ(t(i), 0.995f * target(i) + 0.005f * source(i));
  }
}

}  // namespace
}  // namespace rdip::nn
