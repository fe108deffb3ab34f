# scenario_runner — plays scenarios/*.yaml against a bridge and writes a report.
add_library(rdip_scenario scenario.cpp)
target_include_directories(rdip_scenario PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rdip_scenario PUBLIC rdip::model rdip::core PRIVATE yaml-cpp)

# The service (scenario_runner.h), testable without main().
add_library(rdip_scenario_runner_lib STATIC scenario_runner.cpp report.cpp)
target_link_libraries(rdip_scenario_runner_lib PUBLIC rdip_scenario rdip::security PRIVATE rdip::control rdip::cyclone rdip::json)

add_executable(scenario_runner main.cpp)
target_link_libraries(scenario_runner PRIVATE rdip_scenario_runner_lib rdip::cli CLI11::CLI11)

rdip_add_test(scenario_test SOURCES scenario_test.cpp LIBS rdip_scenario)
rdip_add_test(scenario_runner_test SOURCES scenario_runner_test.cpp LIBS rdip_scenario_runner_lib)
