// Per-period frames (dds.samples: per_period) to and from the per-axis types the rest of the
// runtime works with: the card fills a frame's axes from its batches, the host reads each axis
// in place (wire_batch.hpp) and packs the estimates back.
// Nothing here allocates once the frames' sequences have grown to their steady size.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "edgestamp/core/counter_card.hpp"
#include "edgestamp/dds/axis_result.hpp"
#include "edgestamp/msg/edgestamp_types.h"

namespace edgestamp {

// The fields an axis batch and a frame entry share (same names in both wire types).
template <typename AxisMessage>
void fill_axis_fields(std::uint32_t axis, const RawBatch& batch, const CardProperties& properties,
                      std::uint32_t dropped_events, AxisMessage& out) {
  out.axis(axis);
  out.sample_ticks(batch.sample_ticks_raw);
  out.sample_count(batch.sample_count_raw);
  out.clock_hz(properties.clock_hz);
  out.counts_per_rev(properties.counts_per_rev);
  out.initial_position_rad(properties.initial_position_rad);
  out.counter_bits(static_cast<std::uint8_t>(properties.widths.counter_bits));
  out.timestamp_bits(static_cast<std::uint8_t>(properties.widths.timestamp_bits));
  out.flags(batch.sample_flags);
  out.card_skip(batch.card_skip);
  out.overflow_count(batch.overflow_count + dropped_events);
}

// One axis of a card's period into a frame entry: at most MAX_BATCH_EVENTS events, the
// newest; the rest is counted into overflow_count, as a full FIFO would.
void to_axis_events(std::uint32_t axis, const RawBatch& batch, const CardProperties& properties,
                    msg::AxisEvents& out);

// Appends one estimate of `estimator` (an index into frame.estimators()).
void append_estimate(const AxisResult& estimate, std::uint16_t estimator,
                     msg::EstimateFrame& frame);

// Entry `i` of `frame` as the per-axis estimate (monitors and `echo` read both layouts).
void to_estimate(const msg::EstimateFrame& frame, std::size_t i, msg::Estimate& out);

// The estimator names into frame.estimators(), in the host's configuration order.
void set_estimator_names(const std::vector<std::string>& names, msg::EstimateFrame& frame);

}  // namespace edgestamp
