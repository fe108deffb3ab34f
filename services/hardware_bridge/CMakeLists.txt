# hardware_bridge — the only process that talks to the rig (UDP) and publishes it on Cyclone DDS.
add_library(rdip_bridge_safety safety.cpp)
target_include_directories(rdip_bridge_safety PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

# The service (hardware_bridge.h), testable without main().
add_library(rdip_hardware_bridge_lib STATIC hardware_bridge.cpp)
target_link_libraries(rdip_hardware_bridge_lib
  PUBLIC rdip_bridge_safety rdip::cyclone rdip::rig_protocol rdip::env rdip::estimation rdip::json rdip::core
  PRIVATE rdip::control)

add_executable(hardware_bridge main.cpp)
target_link_libraries(hardware_bridge PRIVATE rdip_hardware_bridge_lib rdip::cli rdip::rig_protocol rdip::model CLI11::CLI11)

rdip_add_test(bridge_safety_test SOURCES safety_test.cpp LIBS rdip_bridge_safety)
rdip_add_test(hardware_bridge_test SOURCES hardware_bridge_test.cpp LIBS rdip_hardware_bridge_lib)
