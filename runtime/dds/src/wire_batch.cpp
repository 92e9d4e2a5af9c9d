#include "edgestamp/dds/wire_batch.hpp"

#include <algorithm>

namespace edgestamp {

WireBatch wire_batch(const msg::EncoderEventBatch& b) noexcept {
  return {b.axis(),           b.sequence_number(), b.sample_ticks(),   b.sample_count(),
          b.clock_hz(),       b.rate_hz(),         b.counts_per_rev(), b.initial_position_rad(),
          b.counter_bits(),   b.timestamp_bits(),  b.flags(),          b.card_skip(),
          b.overflow_count(), b.event_count(),     b.events().size(),  b.events().data(),
          b.publish_time_ns()};
}

WireBatch wire_batch(const msg::EncoderEventFrame& f, const msg::AxisEvents& a) noexcept {
  // A frame's bounded sequence may hold more than a batch (another writer ignoring
  // MAX_BATCH_EVENTS): the count is kept as sent, so that the host's checks refuse it.
  const std::size_t capacity = std::min<std::size_t>(a.events().size(), msg::MAX_BATCH_EVENTS);
  return {a.axis(),           f.sequence_number(), a.sample_ticks(),   a.sample_count(),
          a.clock_hz(),       f.rate_hz(),         a.counts_per_rev(), a.initial_position_rad(),
          a.counter_bits(),   a.timestamp_bits(),  a.flags(),          a.card_skip(),
          a.overflow_count(), a.events().size(),   capacity,           a.events().data(),
          f.publish_time_ns()};
}

bool operator==(const WireBatch& a, const WireBatch& b) noexcept {
  const bool same =
      a.axis == b.axis && a.sequence_number == b.sequence_number &&
      a.sample_ticks == b.sample_ticks && a.sample_count == b.sample_count &&
      a.clock_hz == b.clock_hz && a.rate_hz == b.rate_hz && a.counts_per_rev == b.counts_per_rev &&
      a.initial_position_rad == b.initial_position_rad && a.counter_bits == b.counter_bits &&
      a.timestamp_bits == b.timestamp_bits && a.flags == b.flags && a.card_skip == b.card_skip &&
      a.overflow_count == b.overflow_count && a.event_count == b.event_count &&
      a.publish_time_ns == b.publish_time_ns;
  if (!same || a.event_count > a.event_capacity || b.event_count > b.event_capacity) return same;
  return std::equal(a.events, a.events + a.event_count, b.events);
}

}  // namespace edgestamp
