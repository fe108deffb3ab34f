# rdip::control — model-based controllers: the LQR stabiliser about EP0..EP3.
add_library(rdip_control lqr.cpp rt_loop.cpp)
add_library(rdip::control ALIAS rdip_control)
target_include_directories(rdip_control PUBLIC ${PROJECT_SOURCE_DIR}/libs)
target_link_libraries(rdip_control PUBLIC rdip::model rdip::core Eigen3::Eigen)

rdip_add_test(control_test SOURCES lqr_test.cpp LIBS rdip::control rdip::rig_protocol)
