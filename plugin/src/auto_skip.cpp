#include "auto_skip.hpp"

#include <array>
#include <cmath>

namespace edgestamp {

namespace {

// κ for n events equally spaced over 1 s and an order-m fit extrapolated to the newest one:
// its velocity error is g ε / T from independent position errors ε and b |x^(m+1)| T^m from
// the model (the first neglected Taylor term), and (g ε / T)² + (b x^(m+1) T^m)² is smallest
// at T^(m+1) = g ε / (√m b |x^(m+1)|) = κ ε / |x^(m+1)|. g and b come from the fit itself
// (eq. (4)): its velocity for a unit error at each event, and for x = τ^(m+1) / (m+1)!.
// n = 5, m = 2: g = 4.46, b = 0.090, κ = 35.2.
double optimum_constant(std::uint32_t events, std::uint32_t order) {
  std::array<double, kMaxFitEvents> tau_s{};
  std::array<double, kMaxFitEvents> x_counts{};
  for (std::uint32_t i = 0; i < events; ++i) {
    tau_s[i] = -static_cast<double>(i) / static_cast<double>(events - 1);
  }
  PolynomialAtZero at{};
  double noise_gain_squared = 0.0;
  for (std::uint32_t k = 0; k < events; ++k) {
    x_counts.fill(0.0);
    x_counts[k] = 1.0;
    if (fit_polynomial(order, tau_s.data(), x_counts.data(), events, at)) {
      noise_gain_squared += at.velocity * at.velocity;
    }
  }
  double factorial = 1.0;
  for (std::uint32_t j = 2; j <= order + 1; ++j) factorial *= j;
  for (std::uint32_t i = 0; i < events; ++i) {
    x_counts[i] = std::pow(tau_s[i], order + 1) / factorial;
  }
  double bias_gain = 0.0;
  if (fit_polynomial(order, tau_s.data(), x_counts.data(), events, at)) {
    bias_gain = std::fabs(at.velocity);
  }
  if (!(bias_gain > 0.0)) return 1.0;
  return std::sqrt(noise_gain_squared) / (std::sqrt(static_cast<double>(order)) * bias_gain);
}

}  // namespace

AutoSkip::AutoSkip(std::uint32_t fit_events, std::uint32_t order, const AutoSkipConfig& config)
    : intervals_(fit_events - 1),
      max_stride_(config.max_skip + 1),
      rule_order_(std::min(order, kMaxFitOrder - 1) + 1),
      derivative_events_(std::min(2 * fit_events - 1, kMaxFitEvents)),
      model_counts_(optimum_constant(fit_events, rule_order_ - 1) * config.edge_error_counts),
      max_window_s_(config.max_window_s),
      max_window_power_(std::pow(config.max_window_s, rule_order_)) {}

void AutoSkip::estimate_derivative(const EventHistory& history, double clock_hz) noexcept {
  // x^(d) from an order-d fit through 2n - 1 events at the current stride: twice the span
  // of K, so that at the optimum its own noise is ~1/8 of what it measures (docs).
  const std::size_t held = history.size();
  std::uint32_t stride = stride_;
  const std::size_t reach = std::size_t{derivative_events_ - 1} * stride + 1;
  if (reach > held) {
    stride = static_cast<std::uint32_t>(
        std::max<std::size_t>(1, (held - 1) / std::size_t{derivative_events_ - 1}));
  }
  window_.select(history, stride, derivative_events_);
  const std::uint32_t count = window_.size();
  derivative_valid_ = false;
  if (count < rule_order_ + 2) return;      // not one degree of freedom beyond the polynomial
  std::array<double, kMaxFitEvents> tau_s;  // only [0, count) is written and read
  std::array<double, kMaxFitEvents> x_counts;
  const EdgeEvent newest = window_[0];
  std::int64_t lowest = 0;
  std::int64_t highest = 0;
  for (std::uint32_t i = 0; i < count; ++i) {
    const std::int64_t offset = wrapping_sub(window_[i].edge, newest.edge);
    lowest = std::min(lowest, offset);
    highest = std::max(highest, offset);
    tau_s[i] = static_cast<double>(wrapping_sub(window_[i].ticks, newest.ticks)) / clock_hz;
    x_counts[i] = static_cast<double>(offset);
  }
  // highest >= 0 >= lowest: their distance is exact in uint64 whatever a corrupt batch holds.
  if (static_cast<std::uint64_t>(highest) - static_cast<std::uint64_t>(lowest) < rule_order_) {
    // At most d distinct edges in 2n - 1 events: the axis dithers across them (a vibration
    // below the resolution), and the fit would measure the quantization, not x^(d). The
    // velocity cannot be followed; the longest window averages it to its mean.
    derivative_ = 0.0;
    derivative_valid_ = true;
    return;
  }
  FittedPolynomial fit;
  if (!fit_polynomial(rule_order_, tau_s.data(), x_counts.data(), count, fit)) return;
  double factorial = 1.0;
  for (std::uint32_t j = 2; j <= rule_order_; ++j) factorial *= j;
  derivative_ = std::fabs(factorial * fit.q[rule_order_] /
                          std::pow(fit.half_span_s, static_cast<double>(rule_order_)));
  derivative_valid_ = std::isfinite(derivative_);
}

std::uint32_t AutoSkip::update(const EventHistory& history, double clock_hz) noexcept {
  const std::size_t held = history.size();
  if (held < 2) return settle(0.0, held);
  const EdgeEvent newest = history.back(0).event;
  if (cached_stride_ != stride_ || newest.ticks != cached_newest_.ticks ||
      newest.edge != cached_newest_.edge) {
    estimate_derivative(history, clock_hz);
    cached_stride_ = stride_;
    cached_newest_ = newest;
    // T^d |x^(d)| = κ ε, within T_max (no derivative: straight or constant-acceleration
    // motion). Only here: pow costs more than the rest of the samples without an event.
    target_span_s_ = max_window_s_;
    if (derivative_valid_ && derivative_ * max_window_power_ > model_counts_) {
      target_span_s_ = std::pow(model_counts_ / derivative_, 1.0 / rule_order_);
    }
  }
  // Events in the last T before the newest event, counted in the history (binary search);
  // when the history does not reach back T, scaled from the time it does span. Back from the
  // newest event, not from the sample instant: K ends there, and counted from the sample the
  // stride fell while no event arrived (a turnaround), swapping K for a shorter one that
  // was extrapolated further (the π/4 sine: 1.20 → 0.81 times the best fixed σ, docs).
  const double span_ticks = target_span_s_ * clock_hz;
  const std::int64_t since = wrapping_sub(
      newest.ticks, span_ticks < 0x1p62 ? static_cast<std::int64_t>(span_ticks) : INT64_C(1) << 62);
  const std::size_t in_span = history.count_since(since);
  double events = static_cast<double>(in_span);
  if (in_span == held) {
    const double held_ticks =
        static_cast<double>(wrapping_sub(newest.ticks, history.back(held - 1).event.ticks));
    if (held_ticks > 0.0) events = std::min(events * span_ticks / held_ticks, 1e9);
  }
  // (n-1) strides of s events span T when (n-1) s + 1 events fall in it.
  return settle(events > 1.0 ? (events - 1.0) / intervals_ : 0.0, held);
}

}  // namespace edgestamp
