# rdip::apg — analytic policy gradients: the exact gradient of a policy's closed-loop return,
# backpropagated through the model (Eq. 6 under RK4) and the network (rdip-lab finetune --method apg).
add_library(rdip_apg apg.cpp shac.cpp)
add_library(rdip::apg ALIAS rdip_apg)
target_include_directories(rdip_apg PUBLIC ${PROJECT_SOURCE_DIR}/libs)
target_link_libraries(rdip_apg PUBLIC rdip::policy rdip::env rdip::model rdip::nn rdip::core
  PRIVATE rdip::policy_controller)
find_package(Threads REQUIRED)
target_link_libraries(rdip_apg PRIVATE Threads::Threads)

# tqc: random policies from fresh agents (test_policy.h).
rdip_add_test(apg_test SOURCES apg_test.cpp shac_test.cpp LIBS rdip::apg rdip::eval rdip::tqc)
