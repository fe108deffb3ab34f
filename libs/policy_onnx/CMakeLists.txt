# rdip::policy_onnx — the exported policy as an ONNX model (Debian's libonnx: protobuf classes and
# the checker), and a reader that evaluates the stored graph (Gemm, Relu, Tanh) for the tests.
add_library(rdip_policy_onnx onnx_policy.cpp)
add_library(rdip::policy_onnx ALIAS rdip_policy_onnx)
target_include_directories(rdip_policy_onnx PUBLIC ${PROJECT_SOURCE_DIR}/libs)
target_link_libraries(rdip_policy_onnx PUBLIC rdip::tqc rdip::core PRIVATE onnx onnx_proto protobuf::libprotobuf)

rdip_add_test(policy_onnx_test SOURCES onnx_policy_test.cpp LIBS rdip::policy_onnx)
