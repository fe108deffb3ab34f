#include "tqc/bc.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/rng.h"
#include "tqc/agent.h"

namespace rdip::tqc {
namespace {

// The loss of tqc/bc.h written out, for the finite differences.
double bc_loss(const nn::Matrix<float>& a, const std::vector<float>& d, int from, float lambda) {
  double s = 0;
  for (nn::Index j = from; j < a.cols(); ++j)
    for (nn::Index i = 0; i < a.rows(); ++i)
      s += std::pow(double(a(i, j)) - std::clamp(d[j * a.rows() + i], -0.999f, 0.999f), 2);
  return lambda * s / a.cols();
}

// The backward pass against central differences of the loss, on every entry; columns before
// `from` get no gradient, and what was in d_action stays added to.
TEST(BehaviourCloning, GradientMatchesFiniteDifferences) {
  Rng r(5);
  const int A = 2, B = 6, from = 2;
  const float lambda = 0.7f;
  nn::Matrix<float> a(A, B), g = nn::Matrix<float>::Constant(A, B, 0.25f);
  std::vector<float> d(A * B);
  for (int k = 0; k < A * B; ++k) a.data()[k] = float(r.uniform(-1, 1)), d[k] = float(r.uniform(-1, 1));
  d[3] = 1.0f;  // a clamped demonstration: the target is 0.999
  const float mse = add_bc_gradient(a, d.data(), from, lambda, g);
  EXPECT_NEAR(mse, bc_loss(a, d, from, 1.0f) * B / (B - from), 1e-6);
  for (int j = 0; j < B; ++j)
    for (int i = 0; i < A; ++i) {
      const float h = 1e-3f, x = a(i, j);
      a(i, j) = x + h;
      const double up = bc_loss(a, d, from, lambda);
      a(i, j) = x - h;
      const double down = bc_loss(a, d, from, lambda);
      a(i, j) = x;
      EXPECT_NEAR(g(i, j) - 0.25f, (up - down) / (2 * h), 1e-4) << i << "," << j;
    }
  nn::Matrix<float> none = nn::Matrix<float>::Zero(A, B);
  EXPECT_EQ(add_bc_gradient(a, d.data(), -1, lambda, none), 0.0f);
  EXPECT_EQ(none.norm(), 0.0f);
}

// Through tanh: against central differences of L_bc(tanh(mean)) with respect to the mean.
TEST(BehaviourCloning, GradientOnTheMeanMatchesFiniteDifferences) {
  Rng r(6);
  const int A = 2, B = 5, from = 1;
  const float lambda = 1.3f;
  nn::Matrix<float> m(A, B), a_work, g_work, g = nn::Matrix<float>::Zero(A, B);
  std::vector<float> d(A * B);
  for (int k = 0; k < A * B; ++k) m.data()[k] = float(r.uniform(-2, 2)), d[k] = float(r.uniform(-1, 1));
  add_bc_gradient_on_mean(m, d.data(), from, lambda, a_work, g_work, g);
  auto loss = [&](const nn::Matrix<float>& mean) {
    nn::Matrix<float> a = mean.array().tanh().matrix();
    return bc_loss(a, d, from, lambda);
  };
  for (int j = 0; j < B; ++j)
    for (int i = 0; i < A; ++i) {
      const float h = 1e-3f, x = m(i, j);
      m(i, j) = x + h;
      const double up = loss(m);
      m(i, j) = x - h;
      const double down = loss(m);
      m(i, j) = x;
      EXPECT_NEAR(g(i, j), (up - down) / (2 * h), 2e-4) << i << "," << j;
    }
}

// In the agent: updates on a batch whose demonstration columns all say action 0.9 move the
// deterministic action at those states toward it, much more than the same updates without BC
// (measured: mean |a - 0.9| 0.017 with, 1.316 without).
TEST(BehaviourCloning, PullsTheActorTowardTheDemonstrations) {
  auto distance_after = [](float bc_weight) {
    TqcOptions o;
    o.obs_size = 3, o.act_size = 1, o.actor_hidden = {16}, o.critic_hidden = {16}, o.n_critics = 2;
    o.n_quantiles = 5, o.quantiles_to_drop = 1, o.batch_size = 16, o.seed = 2, o.bc_weight = bc_weight;
    o.actor_lr = 3e-3f, o.initial_alpha = 0.01f, o.learn_alpha = false;  // little entropy pull
    auto agent = Agent::create(o);
    EXPECT_TRUE(agent.ok());
    Rng r(9);
    std::vector<float> obs(3 * 16), act(16), rew(16, 0.0f), next(3 * 16), term(16, 0.0f);
    for (auto& v : obs) v = float(r.uniform(-1, 1));
    for (auto& v : next) v = float(r.uniform(-1, 1));
    for (int j = 0; j < 16; ++j) act[j] = j < 8 ? float(r.uniform(-1, 1)) : 0.9f;
    BatchView b{16, obs.data(), act.data(), rew.data(), next.data(), term.data()};
    b.demo_from = 8;
    UpdateStats st;
    for (int k = 0; k < 500; ++k) EXPECT_TRUE(agent->update(b, &st).ok());
    if (bc_weight > 0) {
      EXPECT_GT(st.bc_error, 0.0f);
    }
    std::vector<float> out(8);
    Rng unused(0);
    agent->act(obs.data() + 3 * 8, 8, out.data(), true, unused);
    double dist = 0;
    for (float v : out) dist += std::abs(v - 0.9f);
    return dist / 8;
  };
  const double with_bc = distance_after(1.0f), without = distance_after(0.0f);
  EXPECT_LT(with_bc, 0.2) << "with " << with_bc << ", without " << without;
  EXPECT_GT(without, 2 * with_bc) << "with " << with_bc << ", without " << without;
}

}  // namespace
}  // namespace rdip::tqc
