#include "naive_difference.hpp"

#include <cmath>

namespace edgestamp {

namespace {

// c[k] - c[k-1] and the like modulo 2^64, as the registers wrap: exact whenever the result
// fits in int64 (always, within one run); int64 arithmetic would be undefined behaviour for
// the readings a corrupt sample can carry, these give a wrong but finite number instead.
constexpr std::int64_t wrapping_sub(std::int64_t a, std::int64_t b) noexcept {
  return static_cast<std::int64_t>(static_cast<std::uint64_t>(a) - static_cast<std::uint64_t>(b));
}

bool all_finite(const Estimate& e) {
  return std::isfinite(e.position) && std::isfinite(e.velocity) && std::isfinite(e.acceleration);
}

}  // namespace

NaiveDifferenceEstimator::NaiveDifferenceEstimator(const Axis& axis) : axis_(axis) {}

void NaiveDifferenceEstimator::reset() noexcept {
  samples_seen_ = 0;
  last_estimate_ = Estimate{};
}

Estimate NaiveDifferenceEstimator::update(const Sample& sample) noexcept {
  Estimate out{};
  if (samples_seen_ > 0 && sample.sample_ticks <= previous_ticks_) {
    out = last_estimate_;
    out.status = status::kBadInput;
    return out;
  }

  const double c = static_cast<double>(sample.sample_count);
  out.position = c * axis_.rad_per_count;
  std::uint32_t status = status::kValid;
  // The differences use no events, but the events say whether the sample interval is what
  // it seems: all of them must lie in (previous sample, this sample]. One after the sample,
  // or older than the previous one, means the time base is broken (typically a time-stamp
  // wrap missed because the controller stalled for longer than one wrap), and then so is
  // period_s below. A register file repeats old events by design and is not checked.
  if (samples_seen_ > 0 && sample.events != nullptr &&
      (sample.flags & EDGESTAMP_SAMPLE_REGISTER_FILE) == 0) {
    for (std::uint32_t i = 0; i < sample.event_count; ++i) {
      const std::int64_t t = sample.events[i].ticks;
      if (t > sample.sample_ticks || t < previous_ticks_) ++out.events_rejected;
    }
    if (out.events_rejected > 0) status |= status::kBadInput;
  }
  if (sample.overflow_count > 0) status |= status::kEventsLost;  // harmless here, but reported
  if (samples_seen_ == 0) {
    status |= status::kWarmingUp;
  } else {
    // T_c is the measured sample interval on the capture clock: equal to the controller
    // period on a fixed-rate card, and still right when a sample comes late.
    const double period_s =
        static_cast<double>(wrapping_sub(sample.sample_ticks, previous_ticks_)) / axis_.clock_hz;
    const double first_difference =
        static_cast<double>(wrapping_sub(sample.sample_count, previous_count_));
    out.velocity = first_difference * axis_.rad_per_count / period_s;
    if (samples_seen_ == 1) {
      status |= status::kWarmingUp;
    } else {
      const double second_difference =
          static_cast<double>(wrapping_sub(wrapping_sub(sample.sample_count, previous_count_),
                                           wrapping_sub(previous_count_, previous2_count_)));
      out.acceleration = second_difference * axis_.rad_per_count / (period_s * period_s);
    }
  }

  previous2_count_ = previous_count_;
  previous_count_ = sample.sample_count;
  previous_ticks_ = sample.sample_ticks;
  if (samples_seen_ < 2) ++samples_seen_;
  if (!all_finite(out)) {
    // Legal but extreme axes (a huge rad_per_count, a clock so fast that a period squared
    // underflows) can overflow; a controller must never see inf or NaN, so hold the last
    // estimate, not valid, as for a sample whose time did not advance.
    const std::uint32_t rejected = out.events_rejected;
    out = last_estimate_;
    out.events_rejected = rejected;
    out.status = status::kBadInput;
    return out;
  }
  out.status = status;
  last_estimate_ = out;
  return out;
}

}  // namespace edgestamp
