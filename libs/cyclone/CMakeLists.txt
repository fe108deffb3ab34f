# rdip::cyclone — RAII wrappers over Cyclone DDS's C API and the real-time plane's topics/QoS.
add_library(rdip_cyclone dds.cpp)
add_library(rdip::cyclone ALIAS rdip_cyclone)
target_include_directories(rdip_cyclone PUBLIC ${PROJECT_SOURCE_DIR}/libs)
target_link_libraries(rdip_cyclone PUBLIC rdip::core rdip::security rdip::idl_rt_cyclone CycloneDDS::ddsc)
# Cyclone's builtin DDS-Security plugins: Debian's libddsc0debian keeps them in a folder of their
# own (/usr/lib/<arch>/libddsc0debian/libdds_security_{auth,ac,crypto}.so), loaded by full path.
find_library(RDIP_DDS_SECURITY_AUTH NAMES dds_security_auth PATH_SUFFIXES libddsc0debian)
if(RDIP_DDS_SECURITY_AUTH)
  get_filename_component(rdip_dds_security_dir ${RDIP_DDS_SECURITY_AUTH} DIRECTORY)
  target_compile_definitions(rdip_cyclone PRIVATE RDIP_CYCLONE_SECURITY_DIR="${rdip_dds_security_dir}")
else()
  message(WARNING "Cyclone DDS security plugins not found (libddsc0debian): secure participants will be refused")
endif()

rdip_add_test(cyclone_test SOURCES dds_test.cpp LIBS rdip::cyclone)
