// The byte layout fuzz_decoder_estimators reads and make_corpus.cpp writes: a card and
// estimator set-up, then controller samples until the input runs out. Fields are ByteReader's
// fixed-width values, in this order:
//
//   header:  u8 counter_bits, u8 timestamp_bits  (selector % 4: 16, 32, 64, or the byte
//                                                 itself, mostly invalid: Error expected)
//            u8 clock                            (kClocksHz[byte % 8])
//            u16 lines, u8 sign                  (rad_per_count = +-2 pi / (4 (lines + 1)))
//            u8 order, u8 events, u16 skip       (mapped into the valid ranges)
//            u8 out_capacity                     (decoder output slots, % 65)
//   sample:  u8 mode                             (kMode* bits)
//            absolute: u64 sample_ticks_raw, u64 sample_count_raw
//            relative: u32 ticks, i8 count step  (from the newest event, or the last
//                                                 sample if there is none)
//            u8 event_count                      (% 97: beyond the 64 a batch holds)
//            per event, absolute: u64 ticks, u64 count;
//                       relative: u16 ticks, i8 count step from the previous reading
//            u32 overflow_count, u8 card_skip
//
// Relative fields make realistic streams (time moving forward, counts stepping by one)
// cheap to reach; absolute ones let the fuzzer put anything in the registers.
#pragma once

#include <cstdint>

namespace edgestamp::fuzz {

inline constexpr double kClocksHz[8] = {1e3, 1e4, 1e6, 2e7, 5e7, 1e8, 1e9, 4e9};

inline constexpr std::uint8_t kModeAbsolute = 1u << 0;      // registers as given, else steps
inline constexpr std::uint8_t kModeRegisterFile = 1u << 1;  // EDGESTAMP_SAMPLE_REGISTER_FILE
inline constexpr std::uint8_t kModeReset = 1u << 2;         // reset decoder and estimators first

inline constexpr unsigned kMaxEventsPerSample = 96;

}  // namespace edgestamp::fuzz
