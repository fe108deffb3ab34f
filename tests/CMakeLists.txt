# Cross-cutting tests (end-to-end runs of the binaries) live here; unit tests sit beside the code.
if(NOT RDIP_BUILD_TESTS)
  return()
endif()

# Shared by the end-to-end tests: run a binary, capture its exit code, stdout and stderr.
add_library(rdip_test_util STATIC test_util/run_command.cpp)
add_library(rdip::test_util ALIAS rdip_test_util)
target_include_directories(rdip_test_util PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

# `rdip sim` end to end: the real binary, checked against model::simulate in-process.
rdip_add_test(sim_cli_test SOURCES sim_cli_test.cpp LIBS rdip::test_util rdip::model)
target_compile_definitions(sim_cli_test PRIVATE RDIP_BIN="$<TARGET_FILE:rdip>"
                                                RDIP_VERSION="${PROJECT_VERSION}")
add_dependencies(sim_cli_test rdip)

# `rdip train --local` end to end: train, checkpoint, SIGTERM, resume, bad input.
rdip_add_test(train_cli_test SOURCES train_cli_test.cpp LIBS rdip::test_util rdip::tqc TIMEOUT 300)
target_compile_definitions(train_cli_test PRIVATE RDIP_BIN="$<TARGET_FILE:rdip>")
add_dependencies(train_cli_test rdip)
