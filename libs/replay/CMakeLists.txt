# rdip::replay — the ring store of transitions shared by `rdip train --local` and the buffer service.
add_library(rdip_replay replay_store.cpp)
add_library(rdip::replay ALIAS rdip_replay)
target_include_directories(rdip_replay PUBLIC ${PROJECT_SOURCE_DIR}/libs)
target_link_libraries(rdip_replay PUBLIC rdip::core)

rdip_add_test(replay_test SOURCES replay_store_test.cpp LIBS rdip::replay)
