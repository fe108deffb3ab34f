# rdip::mpc — a sampling model-predictive controller (MPPI) on the environment's model and
# reward: the reference for what Eq. (16)'s mean reward allows, and a controller option.
add_library(rdip_mpc mppi.cpp)
add_library(rdip::mpc ALIAS rdip_mpc)
target_include_directories(rdip_mpc PUBLIC ${PROJECT_SOURCE_DIR}/libs)
target_link_libraries(rdip_mpc PUBLIC rdip::env rdip::model rdip::core)

# rdip::teacher — `rdip-lab demos`: the deployed controller refined by MPPI, writing demonstrations.
add_library(rdip_teacher teacher.cpp)
add_library(rdip::teacher ALIAS rdip_teacher)
target_link_libraries(rdip_teacher PUBLIC rdip::mpc rdip::planned rdip::trainer rdip::policy_controller rdip::policy)

# rdip::planned — the deployed controller refined by a fresh MPPI plan at every step, from the
# state it measures (rdip evaluate --plan).
add_library(rdip_planned planned_controller.cpp)
add_library(rdip::planned ALIAS rdip_planned)
target_link_libraries(rdip_planned PUBLIC rdip::mpc rdip::policy_controller rdip::policy)

rdip_add_test(mpc_test SOURCES mppi_test.cpp planned_controller_test.cpp LIBS rdip::mpc rdip::planned rdip::policy_controller)
# tqc: a fresh agent's policy of the shipped shape (mpc_bench.cpp).
rdip_add_benchmark(mpc_bench SOURCES mpc_bench.cpp LIBS rdip::planned rdip::tqc)
