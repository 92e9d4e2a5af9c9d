# One controller sample of one axis, as the counter card delivers it
# (topic /<prefix>events). Wire-identical to edgestamp::msg::EncoderEventBatch.

uint32 axis
uint64 sequence_number  # 0, 1, 2, ... per axis
uint64 sample_ticks  # time-stamp register at the sample instant
uint64 sample_count  # counter register at the sample instant
float64 clock_hz  # capture clock of the time stamps [Hz]
float64 rate_hz  # controller sample rate [Hz]
float64 counts_per_rev
float64 initial_position_rad  # position of the count at sequence 0 [rad]
uint8 counter_bits  # 16, 32 or 64
uint8 timestamp_bits  # 16, 32 or 64
uint16 reserved
uint32 flags  # EDGESTAMP_SAMPLE_* (plugin_abi.h)
uint32 card_skip  # skip applied on the card, with a register file
uint32 overflow_count  # events the card's FIFO dropped, oldest first
uint32 event_count  # valid entries of events
RawEvent[64] events  # oldest first
int64 publish_time_ns  # card's steady clock at publish [ns]
