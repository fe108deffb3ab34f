# rdip_add_test(NAME src.cpp... LIBS lib...): one GoogleTest binary, registered with ctest.
# Tests live beside the code they test; the working directory is the test's source folder.
function(rdip_add_test name)
  if(NOT RDIP_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "TIMEOUT" "SOURCES;LIBS;LABELS;RESOURCE_LOCK" ${ARGN})
  if(NOT ARG_TIMEOUT)
    set(ARG_TIMEOUT 120)
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  # A test's own code is set-up and assertions; what it tests is built in its library at the
  # build type's level. -O1 (after CMAKE_CXX_FLAGS_RELEASE's -O3 on the command line, so it
  # wins) takes about a third off compiling a test file (docs/benchmarks.md, "Build and test
  # time (CI)").
  target_compile_options(${name} PRIVATE $<$<NOT:$<CONFIG:Debug>>:${RDIP_TEST_OPTIMIZE}>)
  target_compile_definitions(${name} PRIVATE RDIP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             RDIP_BINARY_DIR="${PROJECT_BINARY_DIR}")
  # LABELS only when given: an empty value would vanish from the list and leave "LABELS" to eat
  # the next property's name (RESOURCE_LOCK became a label, and no lock, for rt_bridge_test).
  set(props TIMEOUT ${ARG_TIMEOUT})
  if(ARG_LABELS)
    list(APPEND props LABELS "${ARG_LABELS}")
  endif()
  include(GoogleTest)
  gtest_discover_tests(${name} WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
                       PROPERTIES ${props}
                       DISCOVERY_TIMEOUT 60)
  # RESOURCE_LOCK (one lock or more): tests holding a lock in common never run at the same time
  # under ctest -j. Set after the discovered tests are included, on the list of them it defines
  # (<name>_TESTS): gtest_discover_tests hands its PROPERTIES on as one flat list, so a second
  # lock would become a property's name.
  if(ARG_RESOURCE_LOCK)
    set(locks_file "${CMAKE_CURRENT_BINARY_DIR}/${name}_locks.cmake")
    file(WRITE "${locks_file}"
         "if(${name}_TESTS)\n"
         "  set_tests_properties(\${${name}_TESTS} PROPERTIES RESOURCE_LOCK \"${ARG_RESOURCE_LOCK}\")\n"
         "endif()\n")
    set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES "${locks_file}")
  endif()
endfunction()

# rdip_add_benchmark(NAME src.cpp... LIBS lib...): a Google Benchmark binary (never a ctest test).
function(rdip_add_benchmark name)
  if(NOT RDIP_BUILD_BENCHMARKS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} benchmark::benchmark benchmark::benchmark_main)
endfunction()
