# rdip::tqc — the TQC agent (Kuznetsov et al. 2020) on libs/nn, its checkpoints, its export to the
# deployable policy (libs/policy) and distillation into one.
add_library(rdip_tqc options.cpp agent.cpp checkpoint.cpp export.cpp distill.cpp)
add_library(rdip::tqc ALIAS rdip_tqc)
target_include_directories(rdip_tqc PUBLIC ${PROJECT_SOURCE_DIR}/libs)
target_link_libraries(rdip_tqc PUBLIC rdip::policy rdip::nn rdip::core)

rdip_add_test(tqc_test SOURCES agent_test.cpp export_test.cpp golden_test.cpp bc_test.cpp distill_test.cpp LIBS rdip::tqc)
rdip_add_test(tqc_learning_test SOURCES learning_test.cpp LIBS rdip::tqc rdip::replay)
rdip_add_benchmark(tqc_bench SOURCES tqc_bench.cpp LIBS rdip::tqc)
