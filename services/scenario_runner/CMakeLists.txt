# scenario_runner — plays scenarios/*.yaml against a bridge and writes a report.
add_library(rdip_scenario scenario.cpp)
target_include_directories(rdip_scenario PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(rdip_scenario PUBLIC rdip::model rdip::core PRIVATE yaml-cpp)

# The service (scenario_runner.h), testable without main().
add_library(rdip_scenario_runner_lib STATIC scenario_runner.cpp report.cpp)
target_link_libraries(rdip_scenario_runner_lib PUBLIC rdip_scenario rdip::security PRIVATE rdip::control rdip::cyclone rdip::json)

add_executable(scenario_runner main.cpp)
target_link_libraries(scenario_runner PRIVATE rdip_scenario_runner_lib CLI11::CLI11)
target_include_directories(scenario_runner PRIVATE ${PROJECT_SOURCE_DIR}/services)  # shared/

rdip_add_test(scenario_test SOURCES scenario_test.cpp LIBS rdip_scenario)
rdip_add_test(scenario_runner_test SOURCES scenario_runner_test.cpp LIBS rdip_scenario_runner_lib)
