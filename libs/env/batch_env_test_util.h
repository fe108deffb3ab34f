// What batch_env_test.cpp and batch_env_deployed_test.cpp share.
#pragma once

#include <gtest/gtest.h>

#include "env/batch_env.h"

namespace rdip::env::test {

// `n` instances under `o`; a failed check where they cannot be made.
inline BatchEnv make(const EnvOptions& o, int n) {
  auto env = BatchEnv::create(o, n);
  EXPECT_TRUE(env.ok()) << (env.ok() ? "" : env.message());
  return std::move(env).value();
}

}  // namespace rdip::env::test
