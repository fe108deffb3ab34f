# rdip::nn — float32 MLPs on Eigen with hand-written backward passes, Adam, Polyak averaging and
# the two TQC heads (tanh-Gaussian policy, quantile Huber loss); see issue 3.
if(RDIP_NATIVE)
  # GCC 12's -Wmaybe-uninitialized false positive inside avx512fintrin.h (see the x86-64-v4
  # kernel below) fires for every Eigen instantiation once -march=native turns AVX-512 on.
  add_compile_options(-Wno-maybe-uninitialized)
  # GCC 12 does not know Zen 5 and makes -march=native tune for znver3, which costs Eigen's
  # AVX-512 GEMM ~27% (measured: 256^3 float product 86 vs 119 GFLOP/s, same load, same flags
  # but -mtune). Generic tuning is what the dispatched x86-64-v4 kernel of portable builds gets.
  set_source_files_properties(gemm_kernel_build.cpp PROPERTIES COMPILE_OPTIONS "-mtune=generic")
endif()

add_library(rdip_nn
  gemm.cpp
  gemm_kernel_build.cpp
  linear.cpp
  relu.cpp
  mlp.cpp
  adam.cpp
  polyak.cpp
  squashed_gaussian.cpp
  quantile_huber.cpp
  grad_check.cpp
  serialize.cpp)
add_library(rdip::nn ALIAS rdip_nn)
target_include_directories(rdip_nn PUBLIC ${PROJECT_SOURCE_DIR}/libs)
target_link_libraries(rdip_nn PUBLIC rdip::core Eigen3::Eigen)

# Portable x86-64 builds carry the float GEMM for three instruction sets and pick one at run time
# (gemm.h); -march=native builds carry one. Each kernel renames Eigen's namespace, see
# gemm_kernel.inc.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64" AND NOT RDIP_NATIVE)
  target_sources(rdip_nn PRIVATE gemm_kernel_x86_64_v3.cpp gemm_kernel_x86_64_v4.cpp)
  set_source_files_properties(gemm_kernel_x86_64_v3.cpp PROPERTIES COMPILE_OPTIONS "-march=x86-64-v3")
  # GCC 12 warns inside its own avx512fintrin.h about Eigen's AVX-512 transposes (a known false
  # positive of -Wmaybe-uninitialized with _mm512_undefined_ps).
  set_source_files_properties(gemm_kernel_x86_64_v4.cpp PROPERTIES COMPILE_OPTIONS
                              "-march=x86-64-v4;-Wno-maybe-uninitialized")
  set_source_files_properties(gemm.cpp gemm_kernel_build.cpp gemm_kernel_x86_64_v3.cpp
                              gemm_kernel_x86_64_v4.cpp PROPERTIES COMPILE_DEFINITIONS
                              RDIP_NN_GEMM_DISPATCH=1)
endif()
# Elementwise loops (Adam, ReLU, the quantile Huber kernel) vectorise through `#pragma omp simd`
# (no OpenMP runtime); no errno from sqrt keeps them vectorisable. Portable builds clone them
# for AVX2 and AVX-512 (simd_clones.h).
set_source_files_properties(adam.cpp relu.cpp quantile_huber.cpp PROPERTIES COMPILE_OPTIONS
                            "-fopenmp-simd;-fno-math-errno")

rdip_add_test(nn_test
  SOURCES gemm_test.cpp linear_test.cpp mlp_test.cpp adam_test.cpp squashed_gaussian_test.cpp
          quantile_huber_test.cpp serialize_test.cpp golden_test.cpp
  LIBS rdip::nn
  LABELS nn)
# Its own binary: it replaces malloc for the whole process to count allocations.
rdip_add_test(nn_alloc_test SOURCES alloc_test.cpp alloc_counter.cpp LIBS rdip::nn LABELS nn)

rdip_add_benchmark(nn_bench SOURCES nn_bench.cpp LIBS rdip::nn)
