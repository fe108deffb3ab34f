# rdip::estimation — the model-based state observer of the encoder path (observer.h), shared by
# the hardware bridge and the environment's deployed path.
add_library(rdip_estimation observer.cpp compensated_difference.cpp)
add_library(rdip::estimation ALIAS rdip_estimation)
target_include_directories(rdip_estimation PUBLIC ${PROJECT_SOURCE_DIR}/libs)
target_link_libraries(rdip_estimation PUBLIC rdip::model)

rdip_add_test(estimation_test SOURCES estimation_test.cpp LIBS rdip::estimation rdip::rig_protocol)
