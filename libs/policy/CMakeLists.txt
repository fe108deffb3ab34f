# rdip::policy — the deployable policy: the .rdpol file (docs/policy_format.md), its network and
# the Eq. (13) observation it reads. Every producer (TQC, distillation, ES, SHAC) writes it and
# every consumer (controller, evaluator, planner) reads it; it links no training algorithm.
add_library(rdip_policy policy.cpp)
add_library(rdip::policy ALIAS rdip_policy)
target_include_directories(rdip_policy PUBLIC ${PROJECT_SOURCE_DIR}/libs)
target_link_libraries(rdip_policy PUBLIC rdip::nn rdip::model rdip::core)

rdip_add_test(policy_test SOURCES policy_test.cpp LIBS rdip::policy)

# rdip::policy_onnx — the policy as an ONNX model (Debian's libonnx: protobuf classes and the
# checker), and a reader that evaluates the stored graph (Gemm, Relu, Tanh) for the tests. A
# separate target so that the real-time controller does not link libonnx.
add_library(rdip_policy_onnx onnx.cpp)
add_library(rdip::policy_onnx ALIAS rdip_policy_onnx)
target_include_directories(rdip_policy_onnx PUBLIC ${PROJECT_SOURCE_DIR}/libs)
target_link_libraries(rdip_policy_onnx PUBLIC rdip::policy rdip::core PRIVATE onnx onnx_proto protobuf::libprotobuf)

rdip_add_test(policy_onnx_test SOURCES onnx_test.cpp LIBS rdip::policy_onnx)
