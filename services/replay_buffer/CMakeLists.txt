# replay_buffer — the training plane's replay buffer service (issue 4).
add_library(rdip_replay_buffer_lib STATIC buffer_snapshot.cpp ingest_log.cpp rate_limiter.cpp replay_buffer.cpp)
target_include_directories(rdip_replay_buffer_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rdip_replay_buffer_lib
  PUBLIC rdip::bus rdip::core rdip::replay
  PRIVATE rdip::idl_train_fastdds rdip::idl_health_fastdds)

add_executable(replay_buffer main.cpp)
target_link_libraries(replay_buffer PRIVATE rdip_replay_buffer_lib CLI11::CLI11)

rdip_add_test(replay_buffer_test SOURCES rate_limiter_test.cpp check_batch_test.cpp ingest_log_test.cpp
              LIBS rdip_replay_buffer_lib rdip::idl_train_fastdds)
