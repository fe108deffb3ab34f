// For the tests of the TQC options' round trip (tqc_options_test.cpp here, and
// tests/plane_argv_test.cpp through the learner's parser): options that differ from the defaults
// in every field the flags carry, and the comparison of every field. Header-only, with gtest.
#pragma once

#include <gtest/gtest.h>

#include "tqc/options.h"

namespace rdip::cli::test {

inline tqc::TqcOptions changed_tqc_options() {
  tqc::TqcOptions o;
  o.actor_hidden = {64, 32, 16};
  o.critic_hidden = {128};
  o.n_critics = 3;
  o.n_quantiles = 17;
  o.quantiles_to_drop = 5;
  o.batch_size = 100;
  o.critic_lr = o.alpha_lr = 1.2345678e-4f;  // one flag, --lr, sets both
  o.actor_lr = 3.3e-5f;
  o.gamma = 0.987654f;
  o.tau = 0.0123f;
  o.initial_alpha = 0.05f;
  o.learn_alpha = false;
  o.target_entropy_auto = false;
  o.target_entropy = -0.75f;
  return o;
}

// Every field of TqcOptions but obs_size, act_size and seed (each binary's own); log_std_min/max
// and bc_weight are no TQC flag's (cli/tqc_options.h): they must stay what `want` has.
inline void expect_same_tqc_options(const tqc::TqcOptions& got, const tqc::TqcOptions& want) {
  EXPECT_EQ(got.actor_hidden, want.actor_hidden);
  EXPECT_EQ(got.critic_hidden, want.critic_hidden);
  EXPECT_EQ(got.n_critics, want.n_critics);
  EXPECT_EQ(got.n_quantiles, want.n_quantiles);
  EXPECT_EQ(got.quantiles_to_drop, want.quantiles_to_drop);
  EXPECT_EQ(got.batch_size, want.batch_size);
  EXPECT_EQ(got.actor_lr, want.actor_lr);
  EXPECT_EQ(got.critic_lr, want.critic_lr);
  EXPECT_EQ(got.alpha_lr, want.alpha_lr);
  EXPECT_EQ(got.gamma, want.gamma);
  EXPECT_EQ(got.tau, want.tau);
  EXPECT_EQ(got.initial_alpha, want.initial_alpha);
  EXPECT_EQ(got.learn_alpha, want.learn_alpha);
  EXPECT_EQ(got.target_entropy_auto, want.target_entropy_auto);
  EXPECT_EQ(got.target_entropy, want.target_entropy);
  EXPECT_EQ(got.log_std_min, want.log_std_min);
  EXPECT_EQ(got.log_std_max, want.log_std_max);
  EXPECT_EQ(got.bc_weight, want.bc_weight);
}

}  // namespace rdip::cli::test
