#include "naive_difference.hpp"

#include <cmath>

#include "estimate_guard.hpp"

namespace edgestamp {

NaiveDifferenceEstimator::NaiveDifferenceEstimator(const Axis& axis) : axis_(axis) {}

void NaiveDifferenceEstimator::reset() noexcept {
  samples_seen_ = 0;
  last_estimate_ = Estimate{};
}

bool NaiveDifferenceEstimator::counter_agrees_with_events(const Sample& sample) const noexcept {
  const std::int64_t moved = wrapping_sub(sample.sample_count, previous_count_);
  const std::uint64_t distance =
      moved >= 0 ? static_cast<std::uint64_t>(moved) : 0 - static_cast<std::uint64_t>(moved);
  if (distance > sample.event_count) return false;
  return sample.event_count == 0 ||
         sample.events[sample.event_count - 1].count == sample.sample_count;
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
    // Each event is one transition, so without reported losses the counter cannot move
    // further than there are events, and it ends where the last event left it. A counter
    // that jumps (a corrupt register, a glitch of 2^31 counts) would otherwise pass as
    // a huge but VALID velocity.
    if (sample.overflow_count == 0 && !counter_agrees_with_events(sample)) {
      status |= status::kBadInput;
    }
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
  // Legal but extreme axes (a huge rad_per_count, a clock so fast that a period squared
  // underflows) can overflow: held, not valid, as a sample whose time did not advance.
  return finish_estimate(out, status, last_estimate_);
}

}  // namespace edgestamp
