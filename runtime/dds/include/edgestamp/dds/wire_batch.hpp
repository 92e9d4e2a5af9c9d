// The edge between the wire types and the per-axis chain: one axis's sample as a per-axis
// batch or an entry of a per-period frame carries it, viewed in place (nothing copied but
// the header's scalars), so both layouts and loaned samples reach the chain the same way.
#pragma once

#include <cstddef>
#include <cstdint>

#include "edgestamp/msg/edgestamp_types.h"

namespace edgestamp {

struct WireBatch {
  std::uint32_t axis = 0;
  std::uint64_t sequence_number = 0;
  std::uint64_t sample_ticks = 0;
  std::uint64_t sample_count = 0;
  double clock_hz = 0.0;
  double rate_hz = 0.0;
  double counts_per_rev = 0.0;
  double initial_position_rad = 0.0;
  unsigned counter_bits = 0;
  unsigned timestamp_bits = 0;
  std::uint32_t flags = 0;
  std::uint32_t card_skip = 0;
  std::uint32_t overflow_count = 0;
  std::size_t event_count = 0;     // as sent: may exceed event_capacity (refused then)
  std::size_t event_capacity = 0;  // entries of `events` a batch may hold (and that exist)
  const msg::RawEvent* events = nullptr;
  long long publish_time_ns = 0;
};

// The views stay valid while the message does.
WireBatch wire_batch(const msg::EncoderEventBatch& batch) noexcept;
WireBatch wire_batch(const msg::EncoderEventFrame& frame, const msg::AxisEvents& axis) noexcept;

// Field by field, and the first event_count events (both within capacity).
bool operator==(const WireBatch& a, const WireBatch& b) noexcept;

}  // namespace edgestamp
