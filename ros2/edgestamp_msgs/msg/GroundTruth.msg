# The simulator's truth at each sample (topic /<prefix>truth).

uint32 axis
uint64 sequence_number
float64 sample_time_s
float64 position
float64 velocity
float64 acceleration
