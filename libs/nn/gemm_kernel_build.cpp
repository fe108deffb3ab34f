// The float GEMM kernel compiled with the build's own flags; see gemm_kernel.inc.
#define RDIP_NN_KERNEL gemm_f32_build
#define RDIP_NN_KERNEL_SIMD gemm_f32_build_simd
#define RDIP_NN_EIGEN_NAMESPACE rdip_nn_eigen_build
#include "nn/gemm_kernel.inc"
