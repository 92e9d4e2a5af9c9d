# One axis of an event frame: an EncoderEventBatch without the frame's common fields.

uint32 axis
uint64 sample_ticks
uint64 sample_count
float64 clock_hz
float64 counts_per_rev
float64 initial_position_rad
uint8 counter_bits
uint8 timestamp_bits
uint16 reserved
uint32 flags
uint32 card_skip
uint32 overflow_count
RawEvent[<=64] events  # oldest first
