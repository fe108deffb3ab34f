# sim_worker — one simulation worker of the training plane (issue 4).
add_library(rdip_sim_worker_lib STATIC delivery.cpp sim_worker.cpp)
target_include_directories(rdip_sim_worker_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rdip_sim_worker_lib
  PUBLIC rdip::bus rdip::env rdip::core rdip::policy_controller
  PRIVATE rdip::bus_plane rdip::tqc rdip::model rdip::idl_train_fastdds rdip::idl_health_fastdds)

add_executable(sim_worker main.cpp)
target_link_libraries(sim_worker PRIVATE rdip_sim_worker_lib rdip::cli rdip::model CLI11::CLI11)
