# rdip::rig_protocol — the rig's UDP protocol (docs/rig_protocol.md): packets, CRC, sequence
# tracking, the UDP socket and the encoder/rate conversions shared by the bridge and the rig.
add_library(rdip_rig_protocol packet.cpp udp.cpp)
add_library(rdip::rig_protocol ALIAS rdip_rig_protocol)
target_include_directories(rdip_rig_protocol PUBLIC ${PROJECT_SOURCE_DIR}/libs)
target_link_libraries(rdip_rig_protocol PUBLIC rdip::core)

rdip_add_test(rig_protocol_test SOURCES packet_test.cpp LIBS rdip::rig_protocol)
