# The simulator's truth of every axis of one card node (topic /<prefix>truth_frames).

uint32 card
uint64 sequence_number
float64 sample_time_s
AxisTruth[<=1024] axes
