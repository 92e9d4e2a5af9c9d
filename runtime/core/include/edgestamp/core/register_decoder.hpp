// Turns the raw, wrapping registers a counter card latches (quadrature counter and
// capture-clock time stamps, 16, 32 or 64 bits wide) into the unwrapped int64 Sample an
// estimator expects. One decoder per axis; it carries the unwrapping state from sample to
// sample, so every sample of the axis must pass through the same decoder, in order.
#pragma once

#include <cstddef>
#include <cstdint>

#include "edgestamp/estimator.hpp"

namespace edgestamp {

// Register widths of one counter card, in bits. Each must be 16, 32 or 64.
struct RegisterWidths {
  unsigned counter_bits = 32;
  unsigned timestamp_bits = 32;
};

// Throws Error naming the bad field and value, e.g. "counter_bits = 24: must be 16, 32 or 64".
void validate(const RegisterWidths& widths);

// One event as the card latched it. Only the low bits of each register width are
// meaningful; anything above them is ignored.
struct RawEvent {
  std::uint64_t ticks;  // capture-clock time stamp register
  std::uint64_t count;  // counter register right after the transition
};

// The low `bits` bits set. A plain (1 << bits) - 1 would be undefined for bits == 64.
constexpr std::uint64_t register_mask(unsigned bits) noexcept {
  return bits >= 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << bits) - 1;
}

// The low `bits` bits of `raw` read as a two's-complement number of that width, so a
// 16-bit 0xFFFF is -1. Used for counter steps and the first counter reading.
constexpr std::int64_t sign_extend(std::uint64_t raw, unsigned bits) noexcept {
  const std::uint64_t mask = register_mask(bits);
  const std::uint64_t sign_bit = (mask >> 1) + 1;
  const std::uint64_t value = raw & mask;
  // Conversion of an out-of-range uint64 to int64 is modular since C++20.
  return static_cast<std::int64_t>((value & sign_bit) != 0 ? value | ~mask : value);
}

class RegisterDecoder {
 public:
  // Throws Error if a width is not 16, 32 or 64.
  explicit RegisterDecoder(RegisterWidths widths);

  const RegisterWidths& widths() const noexcept { return widths_; }

  // Forget the unwrapping state: the next decode() sets a new origin. Real-time safe.
  void reset() noexcept;

  // Unwraps one controller sample and the events latched since the previous one (oldest
  // first) into out[0 .. out_capacity). Returns a Sample whose events point into `out`.
  // If there are more events than out_capacity, only the newest out_capacity are written
  // and the rest are added to overflow_count (the events the card itself dropped).
  // Real-time code: no allocation, no exceptions, no locks, O(event_count).
  // Assumes, as any wrapping register must: a controller period is shorter than one wrap
  // of the time stamp register, and the counter moves less than half its range between
  // two consecutive readings (events or samples).
  Sample decode(std::uint64_t sample_ticks_raw, std::uint64_t sample_count_raw,
                const RawEvent* events, std::size_t event_count, Event* out,
                std::size_t out_capacity, std::uint32_t overflow_count) noexcept;

 private:
  std::int64_t unwrap_count(std::uint64_t count_raw) noexcept;

  RegisterWidths widths_;
  std::uint64_t timestamp_mask_;
  bool has_origin_ = false;
  std::uint64_t last_sample_ticks_raw_ = 0;
  std::int64_t last_sample_ticks_ = 0;
  std::uint64_t last_count_raw_ = 0;
  std::int64_t last_count_ = 0;
};

}  // namespace edgestamp
