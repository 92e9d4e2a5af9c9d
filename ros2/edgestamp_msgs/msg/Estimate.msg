# One estimator's result for one batch (topic /<prefix>estimates).
# Wire-identical to edgestamp::msg::Estimate.

uint32 axis
uint8[32] estimator  # the estimator's name: ASCII, NUL-terminated
uint64 source_sequence_number  # the batch's sequence_number
float64 sample_time_s  # since the axis' sequence 0 [s]
float64 position  # [rad]
float64 velocity  # [rad/s]
float64 acceleration  # [rad/s^2]
uint32 status  # EDGESTAMP_STATUS_* (bits 0..15) and the host's bits (16..): VALID is 1
uint32 events_used
uint32 skip
uint32 events_rejected
int64 source_publish_time_ns  # the batch's publish_time_ns
int64 host_processing_ns  # host: receive to all estimates computed
