# rdip::model — the RDIP dynamics (Eqs. 1-6), parameters, integrators, energy, linearisation.
add_library(rdip_model
  params.cpp
  simulate.cpp
  cvode_integrator.cpp
  cvode_check.cpp
  linearize.cpp
  batch_rk4.cpp)
add_library(rdip::model ALIAS rdip_model)
target_include_directories(rdip_model PUBLIC ${PROJECT_SOURCE_DIR}/libs)
target_link_libraries(rdip_model
  PUBLIC rdip::core Eigen3::Eigen
  PRIVATE yaml-cpp SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared
          SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared)
# The lane loops of batch_rk4 are vectorised through `#pragma omp simd` (no OpenMP runtime).
set_source_files_properties(batch_rk4.cpp PROPERTIES COMPILE_OPTIONS "-fopenmp-simd")

rdip_add_test(model_test
  SOURCES params_test.cpp dynamics_test.cpp energy_test.cpp integrators_test.cpp
          linearize_test.cpp cvode_check_test.cpp batch_rk4_test.cpp
  LIBS rdip::model)

# The cost of the CVODE reference and its error estimate (docs/benchmarks.md, issue 26).
rdip_add_benchmark(cvode_bench SOURCES cvode_bench.cpp LIBS rdip::model)
