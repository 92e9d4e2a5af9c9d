// One estimator's result for one batch as the host computed it, before it goes on the wire:
// an msg::Estimate is made from it per axis (dds.samples: per_axis), an msg::AxisEstimate of
// an estimate frame per period. Plain data: the generated types' accessors are calls into
// another translation unit, and a frame of 256 axes x 3 estimators went through two of them
// per estimate (issue 18, part 4).
#pragma once

#include <cstdint>

namespace edgestamp {

struct AxisResult {
  std::uint64_t source_sequence_number = 0;
  double sample_time_s = 0.0;  // since the axis' sequence 0
  std::int64_t source_publish_time_ns = 0;
  std::uint32_t axis = 0;
  std::uint32_t status = 0;  // EDGESTAMP_STATUS_* and host bits
  std::uint32_t events_used = 0;
  std::uint32_t skip = 0;
  std::uint32_t events_rejected = 0;
  double position = 0.0;      // rad
  double velocity = 0.0;      // rad/s
  double acceleration = 0.0;  // rad/s^2
};

// The per-estimate fields into a wire type that has them (msg::Estimate, msg::AxisEstimate).
template <typename Wire>
void copy_values(const AxisResult& r, Wire& out) {
  out.axis(r.axis);
  out.status(r.status);
  out.events_used(r.events_used);
  out.skip(r.skip);
  out.events_rejected(r.events_rejected);
  out.position(r.position);
  out.velocity(r.velocity);
  out.acceleration(r.acceleration);
}

}  // namespace edgestamp
