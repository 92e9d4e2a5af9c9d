#include "naive_difference.hpp"

namespace edgestamp {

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
  if (sample.overflow_count > 0) status |= status::kEventsLost;  // harmless here, but reported
  if (samples_seen_ == 0) {
    status |= status::kWarmingUp;
  } else {
    // T_c is the measured sample interval on the capture clock: equal to the controller
    // period on a fixed-rate card, and still right when a sample comes late.
    const double period_s =
        static_cast<double>(sample.sample_ticks - previous_ticks_) / axis_.clock_hz;
    const double first_difference = static_cast<double>(sample.sample_count - previous_count_);
    out.velocity = first_difference * axis_.rad_per_count / period_s;
    if (samples_seen_ == 1) {
      status |= status::kWarmingUp;
    } else {
      const double second_difference =
          static_cast<double>(sample.sample_count - 2 * previous_count_ + previous2_count_);
      out.acceleration = second_difference * axis_.rad_per_count / (period_s * period_s);
    }
  }

  previous2_count_ = previous_count_;
  previous_count_ = sample.sample_count;
  previous_ticks_ = sample.sample_ticks;
  if (samples_seen_ < 2) ++samples_seen_;
  out.status = status;
  last_estimate_ = out;
  return out;
}

}  // namespace edgestamp
