# rdip::rig_protocol — the rig's UDP protocol (docs/rig_protocol.md): packets, CRC, the HMAC-SHA256
# tag and key file of an authenticated link, sequence tracking, the receiving end's checks, the UDP
# socket and the encoder/rate conversions shared by the bridge and the rig.
find_package(OpenSSL 3 REQUIRED COMPONENTS Crypto)
add_library(rdip_rig_protocol packet.cpp hmac.cpp link_key.cpp link.cpp udp.cpp)
add_library(rdip::rig_protocol ALIAS rdip_rig_protocol)
target_include_directories(rdip_rig_protocol PUBLIC ${PROJECT_SOURCE_DIR}/libs)
target_link_libraries(rdip_rig_protocol PUBLIC rdip::core OpenSSL::Crypto)

rdip_add_test(rig_protocol_test SOURCES packet_test.cpp hmac_test.cpp link_test.cpp LIBS rdip::rig_protocol)
rdip_add_benchmark(rig_protocol_bench SOURCES rig_protocol_bench.cpp LIBS rdip::rig_protocol)
