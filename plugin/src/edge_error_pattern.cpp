#include "edge_error_pattern.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "polynomial_fit.hpp"

namespace edgestamp {

namespace {

// A quartic: over 16 consecutive events it follows smooth motion, turnarounds of small sines
// included (a cubic's residual there exceeded what a calibration table leaves: calibrated
// skip: auto at π/16 went from 1.00 to 1.49 times calibrated σ = 0), and it cannot follow a
// pattern that repeats every 2 or 4 events (that needs degree 15 or more).
constexpr std::uint32_t kFitOrder = 4;

}  // namespace

void EdgeErrorPattern::analyse_if_due(const EventHistory& history, double clock_hz,
                                      const EdgeCalibration* calibration) noexcept {
  if (events_since_ < kEventsPerAnalysis) return;
  events_since_ = 0;
  Analysis analysis;
  if (!analyse(history, clock_hz, calibration, analysis)) return;
  kept_[next_] = analysis;
  next_ = (next_ + 1) % kKept;
  if (analyses_ < kKept) ++analyses_;
  // The medians, once per analysis (every fourth event), not per sample.
  std::array<double, kKept> values;
  const auto median_of = [&](double Analysis::*member) {
    for (std::uint32_t i = 0; i < analyses_; ++i) values[i] = kept_[i].*member;
    const auto middle = values.begin() + analyses_ / 2;
    std::nth_element(values.begin(), middle, values.begin() + analyses_);
    return *middle;
  };
  median_.within = median_of(&Analysis::within);
  median_.periodic = median_of(&Analysis::periodic);
  median_.period4 = median_of(&Analysis::period4);
}

EdgeErrorPattern::StrideVariances EdgeErrorPattern::variances() const noexcept {
  // Each analysis is unbiased; a noisy one may still be negative: no variance below zero.
  const double within = std::max(median_.within, 0.0);
  const double periodic = std::max(median_.periodic, 0.0);
  const double period4 = std::clamp(median_.period4, 0.0, periodic);
  return {within + periodic, within + period4, within};
}

bool EdgeErrorPattern::analyse(const EventHistory& history, double clock_hz,
                               const EdgeCalibration* calibration, Analysis& out) const noexcept {
  if (history.size() < kWindowEvents) return false;
  std::array<double, kWindowEvents> tau_s;
  std::array<double, kWindowEvents> x_counts;
  std::array<std::uint32_t, kWindowEvents> type;
  const EdgeEvent newest = history.back(0).event;
  const double newest_offset =
      calibration != nullptr ? calibration->offset_counts(newest.edge) : 0.0;
  std::int64_t lowest = 0;
  std::int64_t highest = 0;
  for (std::uint32_t i = 0; i < kWindowEvents; ++i) {
    const EventHistory::Entry& entry = history.back(i);
    if (entry.lost) return false;  // not consecutive: the types would not be what they seem
    const std::int64_t offset = wrapping_sub(entry.event.edge, newest.edge);
    lowest = std::min(lowest, offset);
    highest = std::max(highest, offset);
    tau_s[i] = static_cast<double>(wrapping_sub(entry.event.ticks, newest.ticks)) / clock_hz;
    x_counts[i] = static_cast<double>(offset);
    if (calibration != nullptr) {
      x_counts[i] += calibration->offset_counts(entry.event.edge) - newest_offset;
    }
    type[i] = static_cast<std::uint32_t>(static_cast<std::uint64_t>(entry.event.edge) & 3u);
  }
  // A dither over a few edges shows its motion in the residuals, not the disc.
  if (static_cast<std::uint64_t>(highest) - static_cast<std::uint64_t>(lowest) < 4) return false;
  // The motion and the type offsets together (least squares of both), by backfitting: the
  // polynomial absorbs a little of the pattern, which then shows as scatter within the types
  // (+50 % of a known random part, EdgeErrorPattern.*); fitting again to the positions less
  // the type means takes it back. The two are nearly orthogonal: two rounds suffice.
  std::array<double, 4> sum{};
  std::array<double, 4> count{};
  std::array<double, 4> mean{};
  std::array<double, kWindowEvents> residual;
  std::array<double, kWindowEvents> corrected;
  for (int round = 0; round < 2; ++round) {
    for (std::uint32_t i = 0; i < kWindowEvents; ++i) corrected[i] = x_counts[i] - mean[type[i]];
    FittedPolynomial fit;
    if (!fit_polynomial(kFitOrder, tau_s.data(), corrected.data(), kWindowEvents, fit)) {
      return false;
    }
    sum = {};
    count = {};
    for (std::uint32_t i = 0; i < kWindowEvents; ++i) {
      residual[i] = x_counts[i] - evaluate(fit, tau_s[i]).position;
      sum[type[i]] += residual[i];
      count[type[i]] += 1.0;
    }
    for (double c : count) {
      if (c < 2.0) return false;  // a reversal left a type without its spread
    }
    for (std::uint32_t k = 0; k < 4; ++k) mean[k] = sum[k] / count[k];
  }
  double scatter = 0.0;
  for (std::uint32_t i = 0; i < kWindowEvents; ++i) {
    const double d = residual[i] - mean[type[i]];
    scatter += d * d;
  }
  // Degrees of freedom: 16 residuals less the quartic's 5 and the 3 type offsets beyond its mean.
  double within = scatter / static_cast<double>(kWindowEvents - (kFitOrder + 1) - 3);
  // At least what the latch's rounding to a tick gives ((v / f)² / 12, v the window's mean
  // speed): an exact speed on an ideal disc latches exactly periodic ticks, whose residuals
  // show none of it, and a zero variance would make every stride equally good.
  const double span_s = -tau_s[kWindowEvents - 1];
  if (span_s > 0.0) {
    const double counts_per_tick = std::fabs(x_counts[kWindowEvents - 1]) / (span_s * clock_hz);
    within = std::max(within, counts_per_tick * counts_per_tick / 12.0);
  }
  if (!std::isfinite(within)) return false;

  // a_k = mean_k - their average: the periodic offsets. Each mean holds noise of variance
  // within / count_k; what that adds to the squares is taken off (unbiased estimates).
  const double average = (mean[0] + mean[1] + mean[2] + mean[3]) / 4.0;
  double inverse_sum = 0.0;
  for (double c : count) inverse_sum += 1.0 / c;
  double periodic = 0.0;
  for (std::uint32_t k = 0; k < 4; ++k) {
    const double a = mean[k] - average;
    // var(mean_k - average) = within (1/count_k (1 - 2/4) + sum_j 1/count_j / 16)
    const double noise = within * (0.5 / count[k] + inverse_sum / 16.0);
    periodic += (a * a - noise) / 4.0;
  }
  // The period-4 part is what survives a stride of 2, which pairs type k with k + 2:
  // ((a0 - a2)² + (a1 - a3)²) / 8.
  const double d02 = mean[0] - mean[2];
  const double d13 = mean[1] - mean[3];
  const double period4 = (d02 * d02 - within * (1.0 / count[0] + 1.0 / count[2]) + d13 * d13 -
                          within * (1.0 / count[1] + 1.0 / count[3])) /
                         8.0;
  out = {within, periodic, period4};
  return std::isfinite(periodic) && std::isfinite(period4);
}

}  // namespace edgestamp
