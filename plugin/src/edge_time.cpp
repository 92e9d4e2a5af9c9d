#include "edge_time.hpp"

#include <cmath>

#include "estimate_guard.hpp"

namespace edgestamp {

EdgeTimeEstimator::EdgeTimeEstimator(const Axis& axis, const EdgeTimeConfig& config)
    : axis_(axis), timeout_s_(config.timeout_s) {}

void EdgeTimeEstimator::reset() noexcept {
  started_ = false;
  forget_events(0);
  spans_seen_ = 0;
  last_estimate_ = Estimate{};
}

void EdgeTimeEstimator::forget_events(std::int64_t sample_count) noexcept {
  last_count_ = sample_count;
  have_event_ = false;
  direction_ = 0;
  have_span_ = false;
  velocity_counts_s_ = 0.0;
  acceleration_counts_s2_ = 0.0;
}

Estimate EdgeTimeEstimator::update(const Sample& sample) noexcept {
  if (started_ && sample.sample_ticks <= last_sample_ticks_) {
    return hold_last(last_estimate_, sample);  // time did not advance
  }
  Estimate out{};
  const SampleIntake in = take_in(sample);
  const std::uint32_t event_count = in.event_count;
  std::uint32_t status = in.status;
  out.events_rejected = in.rejected;
  if (sample.overflow_count > 0) status |= status::kEventsLost;

  const bool register_file = (sample.flags & EDGESTAMP_SAMPLE_REGISTER_FILE) != 0;
  if (!started_ || register_file != register_file_) {
    // A new start, or another kind of sample: history of the other kind does not apply.
    forget_events(sample.sample_count);
    if (!register_file) last_count_ = count_before_first_event(sample, event_count);
    register_file_ = register_file;
    started_ = true;
  }
  if (register_file) {
    take_register_file(sample, event_count, out, status);
  } else {
    take_event_stream(sample, event_count, out, status);
    out.events_used = have_span_ ? 2 : 0;  // the two ends of the span
    if (spans_seen_ < 2) status |= status::kWarmingUp;
  }
  out.velocity = velocity_counts_s_;
  out.acceleration = acceleration_counts_s2_;
  apply_standstill_bound(sample.sample_ticks, out, status);

  // The position is the counter, as hostmot2's position pin (not its interpolated one).
  out.position = static_cast<double>(sample.sample_count) * axis_.rad_per_count;
  out.velocity *= axis_.rad_per_count;
  out.acceleration *= axis_.rad_per_count;
  last_sample_ticks_ = sample.sample_ticks;
  return finish_estimate(out, status, last_estimate_);
}

void EdgeTimeEstimator::take_event_stream(const Sample& sample, std::uint32_t event_count,
                                          Estimate& out, std::uint32_t& status) noexcept {
  const bool lost = sample.overflow_count > 0;
  // hostmot2 measures from the newest edge of an earlier sample to the newest of this one;
  // a reversal moves the start to the turning edge, so no span averages across one.
  Edge from = newest_;
  bool have_from = have_event_;
  bool reversed_at_newest = false;
  bool reversed = false;
  bool any = false;
  for (std::uint32_t i = 0; i < event_count; ++i) {
    const Event& event = sample.events[i];
    const std::int64_t step = wrapping_sub(event.count, last_count_);
    if (event.ticks > sample.sample_ticks || (have_event_ && event.ticks < newest_.ticks) ||
        step == 0) {  // after the sample, back in time, or no transition (a duplicate)
      ++out.events_rejected;
      continue;
    }
    if ((step > 1 || step < -1) && !(lost && i == 0)) status |= status::kBadInput;
    const int direction = step > 0 ? 1 : -1;
    reversed_at_newest = have_event_ && direction != direction_;
    reversed = reversed || reversed_at_newest;
    newest_ = {event.ticks, event.count};
    if (reversed_at_newest || !have_from) {
      from = newest_;
      have_from = true;
    }
    last_count_ = event.count;
    direction_ = direction;
    have_event_ = true;
    any = true;
  }
  if (out.events_rejected > 0) status |= status::kBadInput;
  if (sample.sample_count != last_count_) {
    if (!lost) status |= status::kBadInput;  // events missing that the card did not report
    last_count_ = sample.sample_count;
  }
  if (!any) return;
  if (reversed_at_newest) {
    // hostmot2: "If we reversed direction and moved exactly one edge, we can't reliably
    // estimate velocity. The encoder might be balancing on an edge" -- so it is 0.
    have_span_ = false;
    velocity_counts_s_ = 0.0;
    acceleration_counts_s2_ = 0.0;
    return;
  }
  if (reversed) have_span_ = false;  // no acceleration across a reversal
  const bool new_span = from.ticks != newest_.ticks || from.count != newest_.count;
  if (new_span && !measure_span(from, newest_)) status |= status::kBadInput;
}

bool EdgeTimeEstimator::span_velocity(const Edge& from, const Edge& to,
                                      double& velocity_counts_s) const noexcept {
  const double duration_s =
      static_cast<double>(wrapping_sub(to.ticks, from.ticks)) / axis_.clock_hz;
  // One time stamp: nothing to divide by. Longer than the timeout: the axis rested in
  // between, and the span says nothing about the speed now (hostmot2 restarts from rest).
  if (!(duration_s > 0.0 && duration_s < timeout_s_)) return false;
  velocity_counts_s = static_cast<double>(wrapping_sub(to.count, from.count)) / duration_s;
  return std::isfinite(velocity_counts_s);  // else a corrupt count on an absurd clock
}

bool EdgeTimeEstimator::measure_span(const Edge& from, const Edge& to) noexcept {
  double velocity = 0.0;
  if (!span_velocity(from, to, velocity)) {
    if (wrapping_sub(to.ticks, from.ticks) <= 0) return true;  // one time stamp: keep the last
    have_span_ = false;  // a restart from rest (or an overflow, below)
    velocity_counts_s_ = 0.0;
    acceleration_counts_s2_ = 0.0;
    return std::isfinite(velocity);
  }
  acceleration_counts_s2_ = 0.0;
  bool finite = true;
  if (have_span_) {
    // A span's mean velocity is the velocity at its middle under constant acceleration, so
    // the difference of two over the distance of their middles is exact then.
    const double middles_s = 0.5 *
                             (static_cast<double>(wrapping_sub(from.ticks, span_from_.ticks)) +
                              static_cast<double>(wrapping_sub(to.ticks, span_to_.ticks))) /
                             axis_.clock_hz;
    if (middles_s > 0.0) acceleration_counts_s2_ = (velocity - velocity_counts_s_) / middles_s;
    finite = std::isfinite(acceleration_counts_s2_);
    if (!finite) acceleration_counts_s2_ = 0.0;
  }
  velocity_counts_s_ = velocity;
  span_from_ = from;
  span_to_ = to;
  have_span_ = true;
  if (spans_seen_ < 2) ++spans_seen_;
  return finite;
}

void EdgeTimeEstimator::take_register_file(const Sample& sample, std::uint32_t event_count,
                                           Estimate& out, std::uint32_t& status) noexcept {
  // The card repeats its registers (the newest events, skip applied, each count the edge
  // crossed) every sample. Nothing is accumulated from them: the estimate is a function of
  // the three newest registers whose times run backwards from the sample instant.
  out.skip = sample.card_skip;
  Edge registers[3]{};
  std::uint32_t valid = 0;
  std::int64_t previous_ticks = sample.sample_ticks;
  while (valid < event_count && valid < 3) {
    const Event& event = sample.events[event_count - 1 - valid];
    if (event.ticks > previous_ticks) break;
    registers[valid] = {event.ticks, event.count};
    previous_ticks = event.ticks;
    ++valid;
  }
  if (valid < event_count && valid < 3) {
    out.events_rejected += event_count - valid;
    status |= status::kBadInput;
  }
  velocity_counts_s_ = 0.0;
  acceleration_counts_s2_ = 0.0;
  have_event_ = valid > 0;
  if (have_event_) newest_ = registers[0];
  double older_velocity = 0.0;
  const bool have_velocity =
      valid >= 2 && span_velocity(registers[1], registers[0], velocity_counts_s_);
  if (have_velocity && valid >= 3 && span_velocity(registers[2], registers[1], older_velocity)) {
    const double middles_s =
        0.5 * static_cast<double>(wrapping_sub(registers[0].ticks, registers[2].ticks)) /
        axis_.clock_hz;
    acceleration_counts_s2_ = (velocity_counts_s_ - older_velocity) / middles_s;
  }
  out.events_used = valid;
  if (valid < 3) status |= status::kWarmingUp;
}

void EdgeTimeEstimator::apply_standstill_bound(std::int64_t sample_ticks, Estimate& out,
                                               std::uint32_t& status) const noexcept {
  if (!have_event_) return;
  const double dt_s =
      static_cast<double>(wrapping_sub(sample_ticks, newest_.ticks)) / axis_.clock_hz;
  if (dt_s >= timeout_s_) {
    // hostmot2's vel-timeout: no edge for this long and the axis is taken to stand still.
    out.velocity = 0.0;
    out.acceleration = 0.0;
    status |= status::kStandstillBound;
    return;
  }
  bound_to_standstill(dt_s, 1.0, out, status);  // keeps the sign, as hostmot2
}

}  // namespace edgestamp
