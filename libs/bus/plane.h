// The training plane's topic and QoS profile names (idl/train.idl, deploy/qos/), in one place so
// that services and tools cannot drift apart.
#pragma once

namespace rdip::bus::plane {

inline constexpr const char* kTransitions = "rdip/train/transitions";
inline constexpr const char* kInsertFlow = "rdip/train/insert_flow";
inline constexpr const char* kInsertAck = "rdip/train/insert_ack";
inline constexpr const char* kSampleRequest = "rdip/train/sample_request";
inline constexpr const char* kSampleBatch = "rdip/train/sample_batch";
inline constexpr const char* kPriorityUpdate = "rdip/train/priority_update";
inline constexpr const char* kPolicy = "rdip/train/policy";
inline constexpr const char* kLearnerMetrics = "rdip/train/learner_metrics";
inline constexpr const char* kBufferStats = "rdip/train/buffer_stats";
inline constexpr const char* kWorkerStats = "rdip/train/worker_stats";
inline constexpr const char* kHealth = "rdip/health";

// Writer and reader profiles of deploy/qos/rdip_fastdds_profiles.xml.
inline constexpr const char* kTransitionsWriter = "transitions_writer";
inline constexpr const char* kTransitionsReader = "transitions_reader";
inline constexpr const char* kSampleRequestWriter = "sample_request_writer";
inline constexpr const char* kSampleRequestReader = "sample_request_reader";
inline constexpr const char* kSampleBatchWriter = "sample_batch_writer";
inline constexpr const char* kSampleBatchReader = "sample_batch_reader";
inline constexpr const char* kPriorityUpdateWriter = "priority_update_writer";
inline constexpr const char* kPriorityUpdateReader = "priority_update_reader";
inline constexpr const char* kPolicyWriter = "policy_writer";
inline constexpr const char* kPolicyReader = "policy_reader";
inline constexpr const char* kStatsWriter = "stats_writer";
inline constexpr const char* kStatsReader = "stats_reader";

}  // namespace rdip::bus::plane
