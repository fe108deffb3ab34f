# rdip::core — error values, the seeded generator, binary records, atomic file writes, shared
# constants, the run options a resume compares and a fork-join of helper threads (fork_join.h) (header-only: command_line.h, constants.h,
# run_options.h, check_range.h, stop_signal.h, service_main.h: the services' exit codes and skeleton).
find_package(Threads REQUIRED)
add_library(rdip_core binary_io.cpp fork_join.cpp)
add_library(rdip::core ALIAS rdip_core)
target_include_directories(rdip_core PUBLIC ${PROJECT_SOURCE_DIR}/libs ${PROJECT_BINARY_DIR}/generated)
target_link_libraries(rdip_core PUBLIC Threads::Threads)
configure_file(version.h.in ${PROJECT_BINARY_DIR}/generated/core/version.h @ONLY)

# rdip::json — JSON documents through nlohmann-json, laid out for reading (json_write.h): the
# evaluator's report, the services' summaries, the scenario results. Its own target so that only
# what writes JSON links nlohmann-json.
add_library(rdip_json json_write.cpp)
add_library(rdip::json ALIAS rdip_json)
target_link_libraries(rdip_json PUBLIC rdip::core nlohmann_json::nlohmann_json)

rdip_add_test(core_test SOURCES rng_test.cpp binary_io_test.cpp run_options_test.cpp json_write_test.cpp fork_join_test.cpp
              LIBS rdip::core rdip::json)
