# rdip::core — error values and the seeded generator shared by every library. Header-only.
add_library(rdip_core INTERFACE)
add_library(rdip::core ALIAS rdip_core)
target_include_directories(rdip_core INTERFACE ${PROJECT_SOURCE_DIR}/libs)

rdip_add_test(core_test SOURCES rng_test.cpp LIBS rdip::core)
