#include "edgestamp/dds/frames.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>

#include "edgestamp/config/limits.hpp"

namespace edgestamp {

// The configuration refuses what the wire types cannot carry; the two must not drift apart.
static_assert(limits::kMaxAxes == msg::MAX_FRAME_AXES);
static_assert(limits::kMaxFrameEstimators == msg::MAX_FRAME_ESTIMATORS);

void to_axis_events(std::uint32_t axis, const RawBatch& batch, const CardProperties& properties,
                    msg::AxisEvents& out) {
  constexpr std::size_t kCapacity = 64;  // MAX_BATCH_EVENTS
  const std::size_t kept = std::min(batch.events.size(), kCapacity);
  const std::size_t dropped = batch.events.size() - kept;
  fill_axis_fields(axis, batch, properties, static_cast<std::uint32_t>(dropped), out);
  out.events().resize(kept);  // capacity is kept from period to period
  for (std::size_t i = 0; i < kept; ++i) {
    out.events()[i].ticks(batch.events[dropped + i].ticks);
    out.events()[i].count(batch.events[dropped + i].count);
  }
}

void append_estimate(const AxisResult& e, std::uint16_t estimator, msg::EstimateFrame& frame) {
  msg::AxisEstimate& out = frame.estimates().emplace_back();
  copy_values(e, out);
  out.estimator(estimator);
}

void to_estimate(const msg::EstimateFrame& frame, std::size_t i, msg::Estimate& out) {
  const msg::AxisEstimate& e = frame.estimates()[i];
  out.axis(e.axis());
  std::array<char, 32> name{};
  if (e.estimator() < frame.estimators().size()) {
    name = frame.estimators()[e.estimator()].name();
    name.back() = '\0';  // a foreign writer's name may lack its terminator
  }
  out.estimator(name);
  out.source_sequence_number(frame.source_sequence_number());
  out.sample_time_s(frame.sample_time_s());
  out.position(e.position());
  out.velocity(e.velocity());
  out.acceleration(e.acceleration());
  out.status(e.status());
  out.events_used(e.events_used());
  out.skip(e.skip());
  out.events_rejected(e.events_rejected());
  out.source_publish_time_ns(frame.source_publish_time_ns());
  out.host_processing_ns(frame.host_processing_ns());
}

void set_estimator_names(const std::vector<std::string>& names, msg::EstimateFrame& frame) {
  frame.estimators().resize(names.size());
  for (std::size_t i = 0; i < names.size(); ++i) {
    std::array<char, 32> label{};
    std::strncpy(label.data(), names[i].c_str(), label.size() - 1);
    frame.estimators()[i].name(label);
  }
}

}  // namespace edgestamp
