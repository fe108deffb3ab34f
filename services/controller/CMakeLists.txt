# controller — the exported policy or the LQR at 100 Hz on the bridge's State stream.
# The service (controller.h), testable without main().
add_library(rdip_controller_lib STATIC controller.cpp)
target_include_directories(rdip_controller_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rdip_controller_lib
  PUBLIC rdip::policy_controller rdip::planned rdip::policy rdip::security rdip::core
  PRIVATE rdip::cyclone rdip::control rdip::env)

add_executable(controller main.cpp)
target_link_libraries(controller PRIVATE rdip_controller_lib rdip::cli rdip::model CLI11::CLI11)

rdip_add_test(controller_test SOURCES controller_test.cpp LIBS rdip_controller_lib)
