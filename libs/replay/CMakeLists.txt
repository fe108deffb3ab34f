# rdip::replay — the ring store of transitions shared by `rdip train --local` and the buffer
# service, with uniform and (optional) proportional prioritized sampling, and the segment log that
# makes the buffer's accepted transitions durable between snapshots.
add_library(rdip_replay replay_store.cpp prioritized.cpp priority.cpp segment_log.cpp sum_tree.cpp)
add_library(rdip::replay ALIAS rdip_replay)
target_include_directories(rdip_replay PUBLIC ${PROJECT_SOURCE_DIR}/libs)
find_package(Threads REQUIRED)
target_link_libraries(rdip_replay PUBLIC rdip::core PRIVATE Threads::Threads)

rdip_add_test(replay_test SOURCES replay_store_test.cpp segment_log_test.cpp sum_tree_test.cpp prioritized_test.cpp LIBS rdip::replay)
# Its own binary: libs/nn's allocation counter replaces malloc for the whole process.
rdip_add_test(replay_alloc_test SOURCES alloc_test.cpp ${PROJECT_SOURCE_DIR}/libs/nn/alloc_counter.cpp
              LIBS rdip::replay)
