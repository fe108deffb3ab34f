# rdip::sysid — system identification (paper §2.2): recordings, excitation programs, derivative
# estimation, per-pendulum least squares (Eqs. 7-12), the bounded trajectory fit (Ceres) with
# its identifiability report, and open-loop validation. No DDS: the recorder lives in rdip.
add_library(rdip_sysid recording.cpp excitation.cpp derivatives.cpp dataset.cpp least_squares.cpp fit.cpp
                       identifiability.cpp validation.cpp fit_quality.cpp)
add_library(rdip::sysid ALIAS rdip_sysid)
target_include_directories(rdip_sysid PUBLIC ${PROJECT_SOURCE_DIR}/libs)
target_link_libraries(rdip_sysid PUBLIC rdip::model rdip::core PRIVATE Ceres::ceres Eigen3::Eigen)

rdip_add_test(sysid_recording_test SOURCES recording_test.cpp excitation_test.cpp fit_quality_test.cpp LIBS rdip::sysid)
