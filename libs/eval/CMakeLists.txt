# rdip::eval — the evaluation harness: transition matrix, mean reward, recovery (evaluator.cpp),
# the rollouts they run (rollout.h, internal), the robustness sweep (robustness.cpp) and the
# report (report_json.cpp).
add_library(rdip_eval success.cpp evaluator.cpp rollout.cpp robustness.cpp report_json.cpp)
add_library(rdip::eval ALIAS rdip_eval)
target_include_directories(rdip_eval PUBLIC ${PROJECT_SOURCE_DIR}/libs)
target_link_libraries(rdip_eval PUBLIC rdip::env rdip::policy rdip::policy_controller rdip::planned Threads::Threads
                                PRIVATE rdip::json)

# tqc: a random policy from a fresh agent (evaluator_test.cpp).
rdip_add_test(eval_test SOURCES success_test.cpp evaluator_test.cpp LIBS rdip::eval rdip::tqc nlohmann_json::nlohmann_json)
