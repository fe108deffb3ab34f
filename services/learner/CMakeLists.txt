# learner — the training plane's TQC learner (issue 4).
add_library(rdip_learner_lib STATIC learner.cpp)
target_include_directories(rdip_learner_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rdip_learner_lib
  PUBLIC rdip::bus rdip::tqc rdip::core
  PRIVATE rdip::bus_plane rdip::idl_train_fastdds rdip::idl_health_fastdds)

add_executable(learner main.cpp)
target_link_libraries(learner PRIVATE rdip_learner_lib CLI11::CLI11)
target_include_directories(learner PRIVATE ${PROJECT_SOURCE_DIR}/services)  # shared/
