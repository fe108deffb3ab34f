# rdip::mpc — a sampling model-predictive controller (MPPI) on the environment's model and
# reward: the reference for what Eq. (16)'s mean reward allows.
add_library(rdip_mpc mppi.cpp)
add_library(rdip::mpc ALIAS rdip_mpc)
target_include_directories(rdip_mpc PUBLIC ${PROJECT_SOURCE_DIR}/libs)
target_link_libraries(rdip_mpc PUBLIC rdip::env rdip::model rdip::core)

# rdip::teacher — `rdip demos`: the deployed controller refined by MPPI, writing demonstrations.
add_library(rdip_teacher teacher.cpp)
add_library(rdip::teacher ALIAS rdip_teacher)
target_link_libraries(rdip_teacher PUBLIC rdip::mpc rdip::trainer rdip::policy_controller)

rdip_add_test(mpc_test SOURCES mppi_test.cpp LIBS rdip::mpc rdip::policy_controller)
