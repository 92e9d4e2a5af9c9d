# One transition of an encoder as the card latched it: raw registers.

uint64 ticks  # time-stamp register at the transition (low timestamp_bits bits)
uint64 count  # counter register right after the transition (low counter_bits bits)
