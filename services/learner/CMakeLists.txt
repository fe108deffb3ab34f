# learner — the training plane's TQC learner (issue 4).
# With its command line (learner_options.h), for main and for tests/plane_argv_test.cpp.
add_library(rdip_learner_lib STATIC learner.cpp learner_options.cpp)
target_include_directories(rdip_learner_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rdip_learner_lib
  PUBLIC rdip::bus rdip::tqc rdip::cli_tqc rdip::core CLI11::CLI11
  PRIVATE rdip::cli rdip::bus_plane rdip::idl_train_fastdds rdip::idl_health_fastdds)

add_executable(learner main.cpp)
target_link_libraries(learner PRIVATE rdip_learner_lib CLI11::CLI11)
