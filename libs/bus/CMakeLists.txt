# rdip::bus — the training plane's thin layer over Fast DDS (issue 4): participants from named
# QoS profiles (deploy/qos/rdip_fastdds_profiles.xml), typed writers and readers, waitsets.
add_library(rdip_bus bus.cpp)
add_library(rdip::bus ALIAS rdip_bus)
target_include_directories(rdip_bus PUBLIC ${PROJECT_SOURCE_DIR}/libs)
target_link_libraries(rdip_bus PUBLIC rdip::core PRIVATE rdip::security fastrtps fastcdr)
target_compile_definitions(rdip_bus PRIVATE
  RDIP_DEFAULT_QOS_FILE="${PROJECT_SOURCE_DIR}/deploy/qos/rdip_fastdds_profiles.xml")

rdip_add_test(bus_cli_test SOURCES cli_test.cpp LIBS rdip::bus rdip::test_util CLI11::CLI11)
rdip_add_test(bus_test SOURCES bus_test.cpp LIBS rdip::bus rdip::bus_plane rdip::idl_train_fastdds rdip::security TIMEOUT 60)

# rdip::bus_plane — helpers on the training plane's generated types (policy chunking, heartbeats).
add_library(rdip_bus_plane policy_chunks.cpp)
add_library(rdip::bus_plane ALIAS rdip_bus_plane)
target_link_libraries(rdip_bus_plane PUBLIC rdip::bus rdip::idl_train_fastdds rdip::idl_health_fastdds)
