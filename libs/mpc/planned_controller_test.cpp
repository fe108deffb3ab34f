#include "mpc/planned_controller.h"

#include <gtest/gtest.h>

#include "env/batch_env.h"
#include "model/dynamics.h"

namespace rdip::mpc {
namespace {

MppiOptions small() {
  MppiOptions o;
  o.samples = 24, o.horizon = 30, o.sigma = 0.5;
  return o;
}

// The arm turning at 5 rad/s with the pendulums swinging about down-down, toward EP0: u = 0
// leaves the arm turning.
model::State swinging() {
  model::State x = model::equilibrium_state(model::Equilibrium::kDownDown);
  x.dtheta = 5.0, x.alpha += 0.5, x.dbeta = 2.0;
  return x;
}

TEST(PlannedController, EachPlanIsAFunctionOfItsStateAndSeedAlone) {
  const tqc::Policy zero = tqc::Policy::zero(10, 1);
  auto pc = PlannedController::create(zero, env::EnvOptions{}, small(), nullptr);
  ASSERT_TRUE(pc.ok()) << pc.message();
  const model::State x = swinging();
  model::State y = x;
  y.dalpha = 3.0;
  const double a1 = pc->act(x, model::Equilibrium::kDownDown, 0.0, false, 7);
  const double b = pc->act(y, model::Equilibrium::kDownDown, 0.0, false, 8);
  const double c = pc->act(x, model::Equilibrium::kDownDown, 0.0, false, 9);
  const double a2 = pc->act(x, model::Equilibrium::kDownDown, 0.0, false, 7);
  EXPECT_EQ(a1, a2);  // nothing carried over from the calls between
  EXPECT_NE(a1, c);   // the seed draws the noise
  EXPECT_NE(a1, b);
  EXPECT_GE(a1, -1.0);
  EXPECT_LE(a1, 1.0);
  // Where the catch has the pendulums the base action is applied as it is.
  EXPECT_EQ(pc->act(x, model::Equilibrium::kDownDown, 0.25, true, 7), 0.25);
  EXPECT_EQ(pc->u_max(), zero.info().u_max);
}

TEST(PlannedController, StopsTheArmWhereItsPriorDoesNot) {
  const tqc::Policy zero = tqc::Policy::zero(10, 1);
  env::EnvOptions e;
  auto pc = PlannedController::create(zero, e, small(), nullptr);
  ASSERT_TRUE(pc.ok()) << pc.message();
  auto run = [&](bool planned) {
    auto w = env::BatchEnv::create(e, 1);
    EXPECT_TRUE(w.ok());
    w->reset_to(0, swinging(), model::Equilibrium::kDownDown);
    env::StepOutput out;
    double ret = 0;
    for (int k = 0; k < 150; ++k) {
      float a = planned ? static_cast<float>(pc->act(w->state(0), model::Equilibrium::kDownDown, 0.0, false, k)) : 0.0f;
      w->step(&a, out);
      ret += out.reward[0];
    }
    return ret;
  };
  const double alone = run(false), planned = run(true);
  EXPECT_GT(planned, alone + 10.0) << "alone " << alone << ", planned " << planned;
}

TEST(PlannedController, RefusesBadOptionsNamingThem) {
  const tqc::Policy zero = tqc::Policy::zero(10, 1);
  MppiOptions o = small();
  o.samples = 1;
  auto bad = PlannedController::create(zero, env::EnvOptions{}, o, nullptr);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.message().find("samples"), std::string::npos) << bad.message();
  const tqc::Policy wrong = tqc::Policy::zero(7, 1);  // fits no encoding
  auto misfit = PlannedController::create(wrong, env::EnvOptions{}, small(), nullptr);
  ASSERT_FALSE(misfit.ok());
  EXPECT_NE(misfit.message().find("obs 7"), std::string::npos) << misfit.message();
}

}  // namespace
}  // namespace rdip::mpc
