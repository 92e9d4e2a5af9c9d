#include "pll_tracker.hpp"

#include <cmath>
#include <numbers>

#include "estimate_guard.hpp"

namespace edgestamp {

namespace {

double omega_rad_s(const PllTrackerConfig& config) {
  return 2.0 * std::numbers::pi * config.bandwidth_hz;
}

// Events are not used, but as in naive_difference they must lie in (previous sample, this
// sample]; one outside says the time base, and so the measured T, is broken.
std::uint32_t events_outside(const Sample& sample, std::int64_t previous_ticks) noexcept {
  if (sample.events == nullptr || (sample.flags & EDGESTAMP_SAMPLE_REGISTER_FILE) != 0) return 0;
  std::uint32_t outside = 0;
  for (std::uint32_t i = 0; i < sample.event_count; ++i) {
    const std::int64_t t = sample.events[i].ticks;
    if (t > sample.sample_ticks || t < previous_ticks) ++outside;
  }
  return outside;
}

}  // namespace

PllTrackerEstimator::PllTrackerEstimator(const Axis& axis, const PllTrackerConfig& config)
    : axis_(axis) {
  const double omega = omega_rad_s(config);
  if (config.order == 3) {
    // (s + omega)^3 = s^3 + 3 omega s^2 + 3 omega^2 s + omega^3: a triple real pole.
    k1_per_s_ = 3.0 * omega;
    k2_per_s2_ = 3.0 * omega * omega;
    k3_per_s3_ = omega * omega * omega;
    max_period_s_ = kPllStableOmegaT3 / omega;
  } else {
    // ODrive: kp = 2 * bandwidth, ki = 0.25 * kp^2, i.e. (s + omega)^2, a double real pole.
    k1_per_s_ = 2.0 * omega;
    k2_per_s2_ = 0.25 * k1_per_s_ * k1_per_s_;
    k3_per_s3_ = 0.0;
    max_period_s_ = kPllStableOmegaT2 / omega;
  }
}

void PllTrackerEstimator::reset() noexcept {
  started_ = false;
  start_at_rest();
  last_estimate_ = Estimate{};
}

void PllTrackerEstimator::start_at_rest() noexcept {
  offset_counts_ = 0.0;
  velocity_counts_s_ = 0.0;
  acceleration_counts_s2_ = 0.0;
}

Estimate PllTrackerEstimator::update(const Sample& sample) noexcept {
  if (started_ && sample.sample_ticks <= previous_ticks_) {
    Estimate held = last_estimate_;  // time did not advance: hold, not valid
    held.status = status::kBadInput;
    return held;
  }
  Estimate out{};
  std::uint32_t status = 0;
  if (started_) out.events_rejected = events_outside(sample, previous_ticks_);
  if (out.events_rejected > 0) status |= status::kBadInput;
  if (sample.overflow_count > 0) status |= status::kEventsLost;  // harmless here, but reported

  if (!started_) {
    start_at_rest();  // the loop starts on the measured position
    started_ = true;
    status |= status::kWarmingUp;
  } else {
    // T on the capture clock, as naive_difference: right also when a sample comes late.
    const double period_s =
        static_cast<double>(wrapping_sub(sample.sample_ticks, previous_ticks_)) / axis_.clock_hz;
    // The measured position relative to the previous count: a wrap of the count is a step
    // of one, never a jump.
    const double moved_counts =
        static_cast<double>(wrapping_sub(sample.sample_count, previous_count_));
    if (!(period_s < max_period_s_)) {
      // One step with this T would diverge. ODrive refuses such gains outright; a late
      // sample can only be refused: the loop is re-anchored on the measured position,
      // keeps its velocity, and the last estimate is held.
      offset_counts_ = 0.0;
      previous_ticks_ = sample.sample_ticks;
      previous_count_ = sample.sample_count;
      Estimate held = last_estimate_;
      held.status = status::kBadInput;
      held.events_rejected = out.events_rejected;
      return held;
    }
    // Predict over T, compare with the count, correct (ODrive encoder.cpp, Encoder::update,
    // with a continuous error where ODrive floors the predicted position).
    const double predicted_counts = offset_counts_ + velocity_counts_s_ * period_s +
                                    0.5 * acceleration_counts_s2_ * period_s * period_s -
                                    moved_counts;  // predicted position - measured
    const double error_counts = -predicted_counts;
    offset_counts_ = predicted_counts + k1_per_s_ * period_s * error_counts;
    velocity_counts_s_ += acceleration_counts_s2_ * period_s + k2_per_s2_ * period_s * error_counts;
    acceleration_counts_s2_ += k3_per_s3_ * period_s * error_counts;
    if (!(std::isfinite(offset_counts_) && std::isfinite(velocity_counts_s_) &&
          std::isfinite(acceleration_counts_s2_))) {
      start_at_rest();  // corrupt input overflowed the loop: start again on the count
      status |= status::kBadInput | status::kWarmingUp;
    }
  }
  previous_ticks_ = sample.sample_ticks;
  previous_count_ = sample.sample_count;

  out.position = (static_cast<double>(sample.sample_count) + offset_counts_) * axis_.rad_per_count;
  out.velocity = velocity_counts_s_ * axis_.rad_per_count;
  out.acceleration = acceleration_counts_s2_ * axis_.rad_per_count;
  // A huge rad_per_count can still overflow the scaled numbers: held by finish_estimate.
  return finish_estimate(out, status, last_estimate_);
}

}  // namespace edgestamp
