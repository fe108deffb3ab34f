# virtual_rig — the emulated RDIP behind the rig UDP protocol.
add_library(rdip_virtual_rig_sim rig_sim.cpp)
target_include_directories(rdip_virtual_rig_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rdip_virtual_rig_sim PUBLIC rdip::model rdip::rig_protocol rdip::core)

# The service (virtual_rig.h), testable without main().
add_library(rdip_virtual_rig_lib STATIC virtual_rig.cpp)
target_link_libraries(rdip_virtual_rig_lib PUBLIC rdip_virtual_rig_sim rdip::security PRIVATE rdip::control rdip::cyclone)

add_executable(virtual_rig main.cpp)
target_link_libraries(virtual_rig PRIVATE rdip_virtual_rig_lib rdip::cli CLI11::CLI11)

rdip_add_test(virtual_rig_test SOURCES rig_sim_test.cpp LIBS rdip_virtual_rig_sim)
rdip_add_test(virtual_rig_service_test SOURCES virtual_rig_service_test.cpp LIBS rdip_virtual_rig_lib)
