# rdip::security — DDS-Security's certificates, keys and signed governance/permissions documents
# (OpenSSL's libcrypto): made by `rdip security init`, checked before a participant joins.
find_package(OpenSSL REQUIRED)
add_library(rdip_security pki.cpp documents.cpp files.cpp)
add_library(rdip::security ALIAS rdip_security)
target_include_directories(rdip_security PUBLIC ${PROJECT_SOURCE_DIR}/libs)
target_link_libraries(rdip_security PUBLIC rdip::core PRIVATE OpenSSL::Crypto)

rdip_add_test(security_test SOURCES security_test.cpp LIBS rdip::security)
