# rdip::cyclone — RAII wrappers over Cyclone DDS's C API and the real-time plane's topics/QoS.
add_library(rdip_cyclone dds.cpp)
add_library(rdip::cyclone ALIAS rdip_cyclone)
target_include_directories(rdip_cyclone PUBLIC ${PROJECT_SOURCE_DIR}/libs)
target_link_libraries(rdip_cyclone PUBLIC rdip::core rdip::idl_rt_cyclone CycloneDDS::ddsc)

rdip_add_test(cyclone_test SOURCES dds_test.cpp LIBS rdip::cyclone)
