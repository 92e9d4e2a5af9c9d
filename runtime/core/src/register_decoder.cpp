#include "edgestamp/core/register_decoder.hpp"

#include <algorithm>
#include <limits>
#include <string>

#include "edgestamp/core/error.hpp"

namespace edgestamp {

namespace {

void check_width(const char* name, unsigned bits) {
  if (bits != 16 && bits != 32 && bits != 64) {
    throw Error(std::string(name) + " = " + std::to_string(bits) + ": must be 16, 32 or 64");
  }
}

}  // namespace

void validate(const RegisterWidths& widths) {
  check_width("counter_bits", widths.counter_bits);
  check_width("timestamp_bits", widths.timestamp_bits);
}

RegisterDecoder::RegisterDecoder(RegisterWidths widths)
    : widths_(widths), timestamp_mask_(register_mask(widths.timestamp_bits)) {
  validate(widths_);
}

void RegisterDecoder::reset() noexcept { has_origin_ = false; }

std::int64_t RegisterDecoder::unwrap_count(std::uint64_t count_raw) noexcept {
  // Counts move both ways, so the step since the last reading is the signed modular
  // difference: anything within half the register range either side is taken literally.
  // The sum is formed in uint64 because int64 overflow would be undefined; the history of
  // a real axis never gets near 2^63 counts, but a 64-bit register may start anywhere.
  const std::int64_t step = sign_extend(count_raw - last_count_raw_, widths_.counter_bits);
  last_count_ = static_cast<std::int64_t>(static_cast<std::uint64_t>(last_count_) +
                                          static_cast<std::uint64_t>(step));
  last_count_raw_ = count_raw;
  return last_count_;
}

Sample RegisterDecoder::decode(std::uint64_t sample_ticks_raw, std::uint64_t sample_count_raw,
                               const RawEvent* events, std::size_t event_count, Event* out,
                               std::size_t out_capacity, std::uint32_t overflow_count) noexcept {
  // A null array cannot be read or written; treating it as empty keeps decode() total.
  if (events == nullptr) event_count = 0;
  if (out == nullptr) out_capacity = 0;
  constexpr std::size_t kMaxEvents = std::numeric_limits<std::uint32_t>::max();
  const std::size_t kept = std::min({event_count, out_capacity, kMaxEvents});
  const std::size_t dropped = event_count - kept;

  if (!has_origin_) {
    // The origin is chosen so that the ordinary steps below decode the first readings to
    // themselves: a time stamp is a non-negative clock reading, while a counter may well
    // start just below zero (a 16-bit 0xFFFF is -1). The counter origin is the oldest
    // reading of this batch, so the first step walks through it with difference 0.
    const std::uint64_t first_count_raw = event_count > 0 ? events[0].count : sample_count_raw;
    last_count_raw_ = first_count_raw;
    last_count_ = sign_extend(first_count_raw, widths_.counter_bits);
    last_sample_ticks_raw_ = sample_ticks_raw;
    last_sample_ticks_ = static_cast<std::int64_t>(sample_ticks_raw & timestamp_mask_);
    has_origin_ = true;
  }

  // Time only moves forward, so the unsigned modular difference is right for anything up
  // to one full wrap, twice what a signed difference would allow. This is what bounds the
  // controller period: it must be shorter than one wrap of the time stamp register.
  const std::uint64_t sample_ticks =
      static_cast<std::uint64_t>(last_sample_ticks_) +
      ((sample_ticks_raw - last_sample_ticks_raw_) & timestamp_mask_);

  for (std::size_t i = 0; i < event_count; ++i) {
    // Dropped events are still walked through: they keep each counter step short, so the
    // counter stays correct even when far more events arrive than the caller can take.
    const std::int64_t count = unwrap_count(events[i].count);
    if (i < dropped) continue;
    // An event is latched before its sample, so its age (sample - event) is unwrapped as an
    // unsigned difference from the sample rather than from the previous event. That puts it
    // in (sample - 2^bits, sample]: never after its sample, and no half-range ambiguity even
    // when events are sparse.
    const std::uint64_t age_ticks = (sample_ticks_raw - events[i].ticks) & timestamp_mask_;
    out[i - dropped] = Event{static_cast<std::int64_t>(sample_ticks - age_ticks), count};
  }
  const std::int64_t sample_count = unwrap_count(sample_count_raw);

  last_sample_ticks_raw_ = sample_ticks_raw;
  last_sample_ticks_ = static_cast<std::int64_t>(sample_ticks);

  // Saturate rather than wrap: a huge loss must never read as a small one.
  const std::uint64_t lost = std::min<std::uint64_t>(std::uint64_t{overflow_count} + dropped,
                                                     std::numeric_limits<std::uint32_t>::max());

  Sample sample{};
  sample.sample_ticks = last_sample_ticks_;
  sample.sample_count = sample_count;
  sample.events = out;
  sample.event_count = static_cast<std::uint32_t>(kept);
  sample.overflow_count = static_cast<std::uint32_t>(lost);
  return sample;
}

}  // namespace edgestamp
