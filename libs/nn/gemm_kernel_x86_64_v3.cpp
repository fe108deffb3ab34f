// The float GEMM kernel for -march=x86-64-v3; see gemm_kernel.inc.
#define RDIP_NN_KERNEL gemm_f32_x86_64_v3
#define RDIP_NN_KERNEL_SIMD gemm_f32_x86_64_v3_simd
#define RDIP_NN_EIGEN_NAMESPACE rdip_nn_eigen_x86_64_v3
#include "nn/gemm_kernel.inc"
