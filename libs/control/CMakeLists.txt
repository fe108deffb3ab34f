# rdip::control — model-based controllers: the LQR stabiliser about EP0..EP3.
add_library(rdip_control lqr.cpp robust_lqr.cpp rt_loop.cpp)
add_library(rdip::control ALIAS rdip_control)
target_include_directories(rdip_control PUBLIC ${PROJECT_SOURCE_DIR}/libs)
target_link_libraries(rdip_control PUBLIC rdip::model rdip::core Eigen3::Eigen)

rdip_add_test(control_test SOURCES lqr_test.cpp robust_lqr_test.cpp LIBS rdip::control rdip::rig_protocol)

# rdip::policy_controller — the deployed decision: policy, LQR, or policy with the LQR catching
# near the target (the controller service and the evaluator share it).
add_library(rdip_policy_controller policy_controller.cpp batch_catch.cpp)
add_library(rdip::policy_controller ALIAS rdip_policy_controller)
target_link_libraries(rdip_policy_controller PUBLIC rdip::control rdip::policy rdip::env)
rdip_add_test(policy_controller_test SOURCES policy_controller_test.cpp LIBS rdip::policy_controller)
