#include "edgestamp/runtime/simulated_card.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "edgestamp/runtime/error.hpp"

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
  const double whole = std::round(ratio);
  if (std::fabs(ratio - whole) > 1e-9 * ratio) {
    throw Error("card.clock_hz / card.rate_hz = " + std::to_string(ratio) +
                " must be a whole number of clock ticks per controller sample");
  }
  return static_cast<std::int64_t>(whole);
}

double max_step_s(const sim::MotionProfile& profile, double period_s) {
  // The crossing solver needs at most one velocity reversal per step.
  return std::min(period_s / 8.0, profile.shortest_period_s() / 16.0);
}

}  // namespace

SimulatedCard::SimulatedCard(const SimulatedCardSettings& settings,
                             std::shared_ptr<const sim::MotionProfile> profile)
    : settings_(settings),
      profile_(std::move(profile)),
      encoder_(settings.lines, settings.errors),
      simulator_(*profile_, encoder_, 0.0, max_step_s(*profile_, 1.0 / settings.rate_hz)),
      ticks_per_sample_(ticks_per_sample(settings)),
      samples_(0) {
  validate(settings_.widths);
  if (!(std::isfinite(settings_.duration_s) && settings_.duration_s > 0.0)) {
    throw Error("card.duration_s = " + std::to_string(settings_.duration_s) + " must be > 0");
  }
  if (settings_.fifo_depth == 0) throw Error("card.fifo_depth must be at least 1");
  samples_ = static_cast<std::uint64_t>(std::floor(settings_.duration_s * settings_.rate_hz));
  properties_.clock_hz = settings_.clock_hz;
  properties_.rate_hz = settings_.rate_hz;
  properties_.counts_per_rev = static_cast<double>(encoder_.counts_per_rev());
  properties_.widths = settings_.widths;
  // The counter reads `count` while the axis is at or beyond edge `count`: its nominal
  // position is count * rad_per_count.
  properties_.initial_position_rad =
      static_cast<double>(simulator_.count()) * 2.0 * std::numbers::pi / properties_.counts_per_rev;
}

bool SimulatedCard::next(RawBatch& batch) {
  if (next_sample_ >= samples_) return false;
  const std::uint64_t k = next_sample_++;
  const auto sample_ticks = static_cast<std::int64_t>(k) * ticks_per_sample_;
  const double t_s = static_cast<double>(sample_ticks) / settings_.clock_hz;

  crossings_.clear();
  simulator_.advance(t_s, crossings_);

  const std::uint64_t tick_mask = register_mask(settings_.widths.timestamp_bits);
  const std::uint64_t count_mask = register_mask(settings_.widths.counter_bits);
  const auto raw_ticks = [&](std::int64_t ticks) {
    return (static_cast<std::uint64_t>(ticks) + settings_.timestamp_offset) & tick_mask;
  };
  const auto raw_count = [&](std::int64_t count) {
    return (static_cast<std::uint64_t>(count) + settings_.counter_offset) & count_mask;
  };

  // A full FIFO drops its oldest entries: the newest events matter most to the estimator.
  const std::size_t kept = std::min(crossings_.size(), settings_.fifo_depth);
  const std::size_t dropped = crossings_.size() - kept;
  events_dropped_ += dropped;

  batch.sequence = k;
  batch.t_s = t_s;
  batch.sample_ticks_raw = raw_ticks(sample_ticks);
  batch.sample_count_raw = raw_count(simulator_.count());
  batch.overflow_count = static_cast<std::uint32_t>(dropped);
  batch.events.clear();
  for (std::size_t i = dropped; i < crossings_.size(); ++i) {
    // A counter latches on the first clock edge at or after the transition.
    auto ticks = static_cast<std::int64_t>(std::ceil(crossings_[i].t_s * settings_.clock_hz));
    ticks = std::min(ticks, sample_ticks);
    batch.events.push_back({raw_ticks(ticks), raw_count(crossings_[i].count_after)});
  }
  const sim::MotionState truth = profile_->at(t_s);
  batch.truth = TruthSample{truth.position_rad, truth.velocity_rad_s, truth.acceleration_rad_s2};
  return true;
}

}  // namespace edgestamp
