# rdip::core — error values, the seeded generator, binary records, atomic file writes, JSON
# string literals and the run options a resume compares (header-only: command_line.h,
# run_options.h, check_range.h).
add_library(rdip_core binary_io.cpp)
add_library(rdip::core ALIAS rdip_core)
target_include_directories(rdip_core PUBLIC ${PROJECT_SOURCE_DIR}/libs ${PROJECT_BINARY_DIR}/generated)
configure_file(version.h.in ${PROJECT_BINARY_DIR}/generated/core/version.h @ONLY)

rdip_add_test(core_test SOURCES rng_test.cpp binary_io_test.cpp json_text_test.cpp run_options_test.cpp LIBS rdip::core)
