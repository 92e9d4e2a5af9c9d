# Every axis of one card node in one controller period (topic /<prefix>event_frames,
# dds.samples: per_period).

uint32 card  # the id of the card node's first axis
uint64 sequence_number  # 0, 1, 2, ... per card node
float64 rate_hz
int64 publish_time_ns
AxisEvents[<=1024] axes
