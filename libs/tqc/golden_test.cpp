// One whole TQC update against PyTorch (tests/golden/make_tqc_fixtures.py, sb3-contrib's
// TQC.train() step): same weights, batch and noise in, the same updated weights out.
#include <gtest/gtest.h>

#include "nn/golden_fixture.h"
#include "tqc/agent.h"

namespace rdip::tqc {
namespace {

std::vector<float> as_float(const Eigen::MatrixXd& m) {
  return std::vector<float>(m.data(), m.data() + m.size());
}

void set_params(nn::Mlp<float>& mlp, const Eigen::MatrixXd& v) {
  ASSERT_EQ(mlp.num_params(), v.size());
  for (Eigen::Index i = 0; i < v.size(); ++i) mlp.params()[i] = static_cast<float>(v(i));
}

// Max |a - b| / (1 + |b|) over a parameter vector.
double max_error(const nn::Mlp<float>& mlp, const Eigen::MatrixXd& expect) {
  double e = 0;
  for (Eigen::Index i = 0; i < expect.size(); ++i)
    e = std::max(e, std::abs(mlp.params()[i] - expect(i)) / (1 + std::abs(expect(i))));
  return e;
}

TEST(TqcGolden, OneUpdateMatchesPyTorch) {
  auto fx = nn::load_golden_fixture(std::string(RDIP_SOURCE_DIR) + "/tests/golden/fixtures/tqc_update.txt");
  ASSERT_TRUE(fx.ok()) << fx.message();
  TqcOptions o;
  o.obs_size = 5;
  o.act_size = 2;
  o.actor_hidden = o.critic_hidden = {16, 16};
  o.n_critics = 3;
  o.n_quantiles = 5;
  o.quantiles_to_drop = 1;
  o.batch_size = 8;
  o.gamma = 0.99f;
  o.tau = 0.1f;
  o.actor_lr = o.critic_lr = o.alpha_lr = 1e-2f;
  auto created = Agent::create(o);
  ASSERT_TRUE(created.ok()) << created.message();
  Agent agent = std::move(created).value();
  set_params(agent.actor(), fx->at("actor_params"));
  for (int n = 0; n < 3; ++n) {
    set_params(agent.critic(n), fx->at("critic" + std::to_string(n) + "_params"));
    set_params(agent.target(n), fx->at("target" + std::to_string(n) + "_params"));
  }
  agent.set_log_alpha(-0.7f);
  const auto obs = as_float(fx->at("obs")), act = as_float(fx->at("act")),
             next = as_float(fx->at("next_obs")), rew = as_float(fx->at("reward")),
             term = as_float(fx->at("terminal")), npi = as_float(fx->at("noise_pi")),
             nnext = as_float(fx->at("noise_next"));
  UpdateStats st;
  ASSERT_TRUE(agent.update_with_noise({8, obs.data(), act.data(), rew.data(), next.data(), term.data()},
                                      npi.data(), nnext.data(), &st).ok());
  EXPECT_NEAR(st.critic_loss, fx->scalar("critic_loss"), 1e-5 * (1 + std::abs(fx->scalar("critic_loss"))));
  EXPECT_NEAR(st.actor_loss, fx->scalar("actor_loss"), 1e-5 * (1 + std::abs(fx->scalar("actor_loss"))));
  EXPECT_NEAR(st.alpha_loss, fx->scalar("alpha_loss"), 1e-5 * (1 + std::abs(fx->scalar("alpha_loss"))));
  EXPECT_NEAR(agent.log_alpha(), fx->scalar("log_alpha_after"), 1e-6);
  // float32 against float32: Adam normalises each step, so a parameter moves by about lr; the
  // agreement is to float rounding of that step.
  EXPECT_LT(max_error(agent.actor(), fx->at("actor_params_after")), 2e-6);
  for (int n = 0; n < 3; ++n) {
    EXPECT_LT(max_error(agent.critic(n), fx->at("critic" + std::to_string(n) + "_params_after")), 2e-6) << n;
    EXPECT_LT(max_error(agent.target(n), fx->at("target" + std::to_string(n) + "_params_after")), 2e-6) << n;
  }
  // And the check can fail: the parameters did move by much more than the tolerance.
  EXPECT_GT(max_error(agent.actor(), fx->at("actor_params")), 1e-3);
}

}  // namespace
}  // namespace rdip::tqc
