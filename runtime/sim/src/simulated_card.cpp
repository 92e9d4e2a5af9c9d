#include "edgestamp/sim/simulated_card.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>

#include "edgestamp/core/error.hpp"
#include "edgestamp/internal/skip_event_window.hpp"

namespace edgestamp {

namespace {

std::int64_t ticks_per_sample(const SimulatedCardSettings& s) {
  if (!(std::isfinite(s.clock_hz) && s.clock_hz > 0.0)) {
    throw Error("card.clock_hz = " + std::to_string(s.clock_hz) + " must be > 0");
  }
  if (!(std::isfinite(s.rate_hz) && s.rate_hz > 0.0 && s.rate_hz <= s.clock_hz)) {
    throw Error("card.rate_hz = " + std::to_string(s.rate_hz) + " must be in (0, clock_hz]");
  }
  const double ratio = s.clock_hz / s.rate_hz;
  // Beyond 2^53 ticks a sample is no longer a whole number of ticks in a double, and the
  // int64 clock would wrap within a few samples (found by fuzz_yaml_config: 2.5e59).
  constexpr double kMaxTicksPerSample = 9007199254740992.0;  // 2^53
  if (ratio > kMaxTicksPerSample) {
    char text[32];
    std::snprintf(text, sizeof text, "%g", ratio);
    throw Error("card.clock_hz / card.rate_hz = " + std::string(text) +
                " clock ticks per controller sample: at most 2^53");
  }
  const double whole = std::round(ratio);
  if (std::fabs(ratio - whole) > 1e-9 * ratio) {
    throw Error("card.clock_hz / card.rate_hz = " + std::to_string(ratio) +
                " must be a whole number of clock ticks per controller sample");
  }
  return static_cast<std::int64_t>(whole);
}

// duration_s * rate_hz checked before it becomes an integer: 1e300 s overflowed the
// conversion (undefined; it gave 0 samples), and the int64 tick clock of the last sample must
// not overflow. 2^62 ticks leave room for the latch rounding; at 20 MHz they are 7000 years,
// so any real run fits (a live card's memory does not grow with its duration).
std::uint64_t checked_sample_count(const SimulatedCardSettings& s, std::int64_t ticks_per_sample) {
  const double samples = std::floor(s.duration_s * s.rate_hz);
  constexpr double kMaxTicks = 4611686018427387904.0;  // 2^62
  char text[160];
  if (!(samples * static_cast<double>(ticks_per_sample) <= kMaxTicks)) {
    std::snprintf(text, sizeof text,
                  "card.duration_s = %g s at %g Hz is %g samples of %lld clock ticks: the card's "
                  "clock counts at most 2^62 ticks (%g s)",
                  s.duration_s, s.rate_hz, samples, static_cast<long long>(ticks_per_sample),
                  kMaxTicks / s.clock_hz);
    throw Error(text);
  }
  if (samples < 1.0) {
    std::snprintf(text, sizeof text,
                  "card.duration_s = %g s at %g Hz is less than one controller sample",
                  s.duration_s, s.rate_hz);
    throw Error(text);
  }
  return static_cast<std::uint64_t>(samples);
}

}  // namespace

SimulatedCard::~SimulatedCard() = default;

SimulatedCard::SimulatedCard(const SimulatedCardSettings& settings,
                             std::shared_ptr<const sim::MotionProfile> profile)
    : settings_(settings),
      profile_(std::move(profile)),
      encoder_(settings.lines, settings.errors),
      simulator_(*profile_, encoder_, 0.0, sim::max_step_for(*profile_, 1.0 / settings.rate_hz)),
      ticks_per_sample_(ticks_per_sample(settings)),
      samples_(0) {
  validate(settings_.widths);
  if (!(std::isfinite(settings_.duration_s) && settings_.duration_s > 0.0)) {
    throw Error("card.duration_s = " + std::to_string(settings_.duration_s) + " must be > 0");
  }
  if (settings_.fifo_depth == 0) throw Error("card.fifo_depth must be at least 1");
  if (!(std::isfinite(settings_.clock_jitter_ns) && settings_.clock_jitter_ns >= 0.0 &&
        settings_.clock_jitter_ns <= 1e6)) {
    throw Error("card.clock_jitter_ns = " + std::to_string(settings_.clock_jitter_ns) +
                " must be in [0, 1e6] (ns RMS)");
  }
  // Its own stream (seed mixed with a constant): the encoder's draws stay as they were.
  jitter_generator_.seed(settings_.errors.seed ^ 0x9e3779b97f4a7c15ULL);
  if (settings_.hardware_skip_registers == 1 || settings_.hardware_skip_registers > kMaxFitEvents) {
    throw Error(
        "card.hardware_skip.registers = " + std::to_string(settings_.hardware_skip_registers) +
        " must be in [2, " + std::to_string(kMaxFitEvents) + "]");
  }
  if (settings_.hardware_skip_registers > 0) {
    registers_ = std::make_unique<SkipEventWindow>();
    registers_->configure(settings_.hardware_skip_registers, settings_.hardware_skip);
  }
  count_before_ = simulator_.count();
  samples_ = checked_sample_count(settings_, ticks_per_sample_);
  properties_.clock_hz = settings_.clock_hz;
  properties_.rate_hz = settings_.rate_hz;
  properties_.counts_per_rev = static_cast<double>(encoder_.counts_per_rev());
  properties_.widths = settings_.widths;
  properties_.fifo_depth = registers_ ? settings_.hardware_skip_registers : settings_.fifo_depth;
  properties_.delivers_register_file = registers_ != nullptr;
  // The counter reads `count` while the axis is at or beyond edge `count`: its nominal
  // position is count * rad_per_count.
  properties_.initial_position_rad =
      static_cast<double>(simulator_.count()) * 2.0 * std::numbers::pi / properties_.counts_per_rev;
}

std::int64_t SimulatedCard::latch_ticks(double t_s, std::int64_t sample_ticks) const {
  // A counter latches on the first clock edge at or after the transition.
  const auto ticks = static_cast<std::int64_t>(std::ceil(t_s * settings_.clock_hz));
  return std::min(ticks, sample_ticks);
}

std::uint64_t SimulatedCard::raw_ticks(std::int64_t ticks) const {
  return (static_cast<std::uint64_t>(ticks) + settings_.timestamp_offset) &
         register_mask(settings_.widths.timestamp_bits);
}

std::uint64_t SimulatedCard::raw_count(std::int64_t count) const {
  return (static_cast<std::uint64_t>(count) + settings_.counter_offset) &
         register_mask(settings_.widths.counter_bits);
}

void SimulatedCard::latch_fifo(std::int64_t sample_ticks, RawBatch& batch) {
  // A full FIFO drops its oldest entries: the newest events matter most to the estimator.
  const std::size_t kept = std::min(crossings_.size(), settings_.fifo_depth);
  const std::size_t dropped = crossings_.size() - kept;
  events_dropped_ += dropped;
  batch.overflow_count = static_cast<std::uint32_t>(dropped);
  batch.sample_flags = 0;
  batch.card_skip = 0;
  for (std::size_t i = dropped; i < crossings_.size(); ++i) {
    batch.events.push_back({raw_ticks(latch_ticks(crossings_[i].t_s, sample_ticks)),
                            raw_count(crossings_[i].count_after)});
  }
}

void SimulatedCard::latch_register_file(std::int64_t sample_ticks, RawBatch& batch) {
  // The card sees every transition, so it knows the direction and latches the edge crossed.
  for (const sim::Crossing& c : crossings_) {
    const std::int64_t edge = c.count_after > count_before_ ? c.count_after : c.count_after + 1;
    registers_->push({latch_ticks(c.t_s, sample_ticks), edge});
    count_before_ = c.count_after;
  }
  batch.overflow_count = 0;
  batch.sample_flags = EDGESTAMP_SAMPLE_REGISTER_FILE;
  batch.card_skip = settings_.hardware_skip;
  for (std::uint32_t i = registers_->size(); i-- > 0;) {  // oldest first
    batch.events.push_back({raw_ticks((*registers_)[i].ticks), raw_count((*registers_)[i].edge)});
  }
}

void SimulatedCard::add_jitter(double previous_sample_t_s, double sample_t_s) {
  const double rms_s = settings_.clock_jitter_ns * 1e-9;
  // A card latches an edge when it happens: never into an earlier sample than the edge's own.
  const double earliest_s = std::min(previous_sample_t_s + 1.0 / settings_.clock_hz, sample_t_s);
  for (sim::Crossing& c : crossings_) {
    // Box-Muller from the generator's raw bits (the standard distributions differ between
    // standard libraries; this stream is the same everywhere).
    const double u1 = 1.0 - static_cast<double>(jitter_generator_() >> 11) * 0x1.0p-53;
    const double u2 = static_cast<double>(jitter_generator_() >> 11) * 0x1.0p-53;
    const double z = std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
    const double t = c.t_s + rms_s * std::clamp(z, -3.0, 3.0);
    c.t_s = std::clamp(t, std::max(last_latched_t_s_, earliest_s), sample_t_s);
    last_latched_t_s_ = c.t_s;
  }
}

bool SimulatedCard::next(RawBatch& batch) {
  if (next_sample_ >= samples_) return false;
  const std::uint64_t k = next_sample_++;
  const auto sample_ticks = static_cast<std::int64_t>(k) * ticks_per_sample_;
  const double t_s = static_cast<double>(sample_ticks) / settings_.clock_hz;

  crossings_.clear();
  simulator_.advance(t_s, crossings_);
  if (settings_.clock_jitter_ns > 0.0) {
    add_jitter(static_cast<double>(sample_ticks - ticks_per_sample_) / settings_.clock_hz, t_s);
  }

  batch.sequence = k;
  batch.t_s = t_s;
  batch.sample_ticks_raw = raw_ticks(sample_ticks);
  batch.sample_count_raw = raw_count(simulator_.count());
  batch.events.clear();
  if (settings_.hardware_skip_registers > 0) {
    latch_register_file(sample_ticks, batch);
  } else {
    latch_fifo(sample_ticks, batch);
  }
  const sim::MotionState truth = profile_->at(t_s);
  batch.truth = TruthSample{truth.position_rad, truth.velocity_rad_s, truth.acceleration_rad_s2};
  return true;
}

}  // namespace edgestamp
