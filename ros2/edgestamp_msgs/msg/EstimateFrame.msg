# Every estimate of one event frame (topic /<prefix>estimate_frames).

uint32 card  # the event frame's card
uint64 source_sequence_number
float64 sample_time_s
int64 source_publish_time_ns
int64 host_processing_ns
EstimatorName[<=16] estimators
AxisEstimate[<=16384] estimates
