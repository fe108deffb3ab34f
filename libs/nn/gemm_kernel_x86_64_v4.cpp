// The float GEMM kernel for -march=x86-64-v4; see gemm_kernel.inc.
#define RDIP_NN_KERNEL gemm_f32_x86_64_v4
#define RDIP_NN_KERNEL_SIMD gemm_f32_x86_64_v4_simd
#define RDIP_NN_EIGEN_NAMESPACE rdip_nn_eigen_x86_64_v4
#include "nn/gemm_kernel.inc"
