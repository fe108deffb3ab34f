# rdip::trainer — `rdip train --local`: environments, replay store and TQC in one process.
add_library(rdip_trainer local_trainer.cpp learn_step.cpp demos.cpp)
add_library(rdip::trainer ALIAS rdip_trainer)
target_include_directories(rdip_trainer PUBLIC ${PROJECT_SOURCE_DIR}/libs)
target_link_libraries(rdip_trainer PUBLIC rdip::env rdip::tqc rdip::policy rdip::replay rdip::policy_controller)

rdip_add_test(trainer_test SOURCES local_trainer_test.cpp demos_test.cpp LIBS rdip::trainer)
rdip_add_benchmark(trainer_bench SOURCES trainer_bench.cpp LIBS rdip::trainer)
