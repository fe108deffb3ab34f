# rdip::replay — the ring store of transitions shared by `rdip train --local` and the buffer
# service, with uniform and (optional) proportional prioritized sampling.
add_library(rdip_replay replay_store.cpp prioritized.cpp priority.cpp sum_tree.cpp)
add_library(rdip::replay ALIAS rdip_replay)
target_include_directories(rdip_replay PUBLIC ${PROJECT_SOURCE_DIR}/libs)
target_link_libraries(rdip_replay PUBLIC rdip::core)

rdip_add_test(replay_test SOURCES replay_store_test.cpp sum_tree_test.cpp prioritized_test.cpp LIBS rdip::replay)
# Its own binary: libs/nn's allocation counter replaces malloc for the whole process.
rdip_add_test(replay_alloc_test SOURCES alloc_test.cpp ${PROJECT_SOURCE_DIR}/libs/nn/alloc_counter.cpp
              LIBS rdip::replay)
