# controller — the exported policy or the LQR at 100 Hz on the bridge's State stream.
add_executable(controller main.cpp)
target_link_libraries(controller PRIVATE rdip::policy_controller rdip::planned rdip::cyclone rdip::env rdip::policy CLI11::CLI11)
target_include_directories(controller PRIVATE ${PROJECT_SOURCE_DIR}/services)
