// What every strategy needs between raw registers and a published estimate: differences of
// wrapping readings that are never undefined behaviour, and the rule that a controller never
// sees inf or NaN.
#pragma once

#include <cmath>
#include <cstdint>

#include "edgestamp/estimator.hpp"

namespace edgestamp {

// Differences of two tick or count readings, modulo 2^64 as the registers they come from:
// exact whenever the result fits in int64, which it always does within one run (2^63 ticks
// are 292 years at 1 GHz). Plain int64 arithmetic would be undefined behaviour for inputs
// further apart, which a corrupt sample can deliver; these give a wrong but finite number,
// and an estimate that goes non-finite from it is caught by hold_if_not_finite().
constexpr std::int64_t wrapping_sub(std::int64_t a, std::int64_t b) noexcept {
  return static_cast<std::int64_t>(static_cast<std::uint64_t>(a) - static_cast<std::uint64_t>(b));
}
constexpr std::int64_t wrapping_add(std::int64_t a, std::int64_t b) noexcept {
  return static_cast<std::int64_t>(static_cast<std::uint64_t>(a) + static_cast<std::uint64_t>(b));
}

// With no edge for dt seconds the axis moved less than the width w of its count interval in
// that time: |v| <= w / dt on average (LinuxCNC's encoder and hostmot2, IHMC's fitting
// processor; w = 1 count on an ideal encoder). The same argument for a constant acceleration:
// a parabola that starts on an edge and stays within +-w for dt seconds has
// |a| <= (2 + sqrt 2)^2 w / dt^2. Without it, an order-2 fit keeps reporting its last
// acceleration through an hour of standstill.
inline constexpr double kStandstillVelocityCounts = 1.0;
inline constexpr double kStandstillAccelerationCounts = 11.656854249492380;  // (2 + sqrt(2))^2

// Bounds out's velocity and acceleration [counts] as above, for dt_s seconds since the newest
// edge and a count interval interval_counts wide; flags STANDSTILL_BOUND when either binds.
inline void bound_to_standstill(double dt_s, double interval_counts, Estimate& out,
                                std::uint32_t& status) noexcept {
  if (!(dt_s > 0.0)) return;
  const double v_max = kStandstillVelocityCounts * interval_counts / dt_s;
  if (std::fabs(out.velocity) > v_max) {
    out.velocity = std::copysign(v_max, out.velocity);
    status |= status::kStandstillBound;
  }
  const double a_max = kStandstillAccelerationCounts * interval_counts / (dt_s * dt_s);
  if (std::fabs(out.acceleration) > a_max) {
    out.acceleration = std::copysign(a_max, out.acceleration);
    status |= status::kStandstillBound;
  }
}

// What an event strategy's update() reads from a sample before anything else. Events
// announced without an array (`events` null) are rejected: BAD_INPUT, not read.
struct SampleIntake {
  std::uint32_t event_count = 0;  // events that can be read
  std::uint32_t rejected = 0;     // announced but not given
  std::uint32_t status = 0;       // BAD_INPUT when any was
};
inline SampleIntake take_in(const Sample& sample) noexcept {
  SampleIntake in;
  in.event_count = sample.events != nullptr ? sample.event_count : 0;
  in.rejected = sample.event_count - in.event_count;
  if (in.rejected > 0) in.status = status::kBadInput;
  return in;
}

// The counter value before the first event an estimator sees, which no event reports: the
// first event's transition is taken to point the way the counter went between it and the
// sample. Without events, the sample's count.
inline std::int64_t count_before_first_event(const Sample& sample,
                                             std::uint32_t event_count) noexcept {
  if (event_count == 0) return sample.sample_count;
  const std::int64_t first = sample.events[0].count;
  return wrapping_add(first, sample.sample_count >= first ? -1 : 1);
}

// For a sample whose time did not advance, where nothing can be trusted: the last estimate
// again, flagged BAD_INPUT and not VALID, with every event of the sample rejected.
inline Estimate hold_last(const Estimate& last, const Sample& sample) noexcept {
  Estimate held = last;
  held.status = status::kBadInput;
  held.events_rejected = sample.event_count;
  return held;
}

inline bool all_finite(const Estimate& e) noexcept {
  return std::isfinite(e.position) && std::isfinite(e.velocity) && std::isfinite(e.acceleration);
}

// Publishes `out` with `status` | VALID and remembers it, or, when it is not finite (a legal
// but extreme axis overflowing, a corrupt sample), holds `last` flagged BAD_INPUT and not
// VALID, keeping out's events_rejected. Returns what to publish.
inline Estimate finish_estimate(Estimate out, std::uint32_t status_bits, Estimate& last) noexcept {
  if (!all_finite(out)) {
    const std::uint32_t rejected = out.events_rejected;
    out = last;
    out.events_rejected = rejected;
    out.status = status::kBadInput;
    return out;
  }
  out.status = status_bits | status::kValid;
  last = out;
  return out;
}

}  // namespace edgestamp
