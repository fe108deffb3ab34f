# rdip::env — the paper's training environment (§3.1, §3.3), batched.
add_library(rdip_env options.cpp batch_env.cpp)
add_library(rdip::env ALIAS rdip_env)
target_include_directories(rdip_env PUBLIC ${PROJECT_SOURCE_DIR}/libs)
# policy: the observation (policy/observation.h). rig_protocol and estimation: the encoders, the
# rate estimator and the observer of the deployed path (EnvOptions::encoders).
target_link_libraries(rdip_env PUBLIC rdip::policy rdip::model rdip::core rdip::rig_protocol rdip::estimation)

rdip_add_test(env_test SOURCES reward_test.cpp batch_env_test.cpp batch_env_deployed_test.cpp LIBS rdip::env)
rdip_add_benchmark(env_bench SOURCES env_bench.cpp LIBS rdip::env)
