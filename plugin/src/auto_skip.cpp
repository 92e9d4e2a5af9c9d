#include "auto_skip.hpp"

#include <array>
#include <cmath>

namespace edgestamp {

namespace {

// The velocity error of an order-m fit through n events equally spaced over T = 1 s and
// extrapolated to the newest one (eq. (4)): g for independent unit errors at each event (the
// RMS gain), b for x = τ^(m+1) / (m+1)! (the first neglected Taylor term). Over T the error is
// g ε / T and b |x^(m+1)| T^m; (g ε / T)² + (b x^(m+1) T^m)² is smallest at
// T^(m+1) = g ε / (√m b |x^(m+1)|). n = 5, m = 2: g = 4.46, b = 0.090.
struct FitGains {
  double noise = 1.0;
  double bias = 0.0;
};

FitGains fit_gains(std::uint32_t events, std::uint32_t order) {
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
  FitGains gains;
  gains.noise = std::sqrt(noise_gain_squared);
  if (fit_polynomial(order, tau_s.data(), x_counts.data(), events, at)) {
    gains.bias = std::fabs(at.velocity);
  }
  return gains;
}

// The standard error of x^(d) from an order-d fit through n events equally spaced over
// T = 1 s, per unit independent edge error: its RMS response to a unit error at each event.
double derivative_noise_gain(std::uint32_t events, std::uint32_t order) {
  std::array<double, kMaxFitEvents> tau_s{};
  std::array<double, kMaxFitEvents> x_counts{};
  for (std::uint32_t i = 0; i < events; ++i) {
    tau_s[i] = -static_cast<double>(i) / static_cast<double>(events - 1);
  }
  double factorial = 1.0;
  for (std::uint32_t j = 2; j <= order; ++j) factorial *= j;
  double sum_squares = 0.0;
  for (std::uint32_t k = 0; k < events; ++k) {
    x_counts.fill(0.0);
    x_counts[k] = 1.0;
    FittedPolynomial fit;
    if (!fit_polynomial(order, tau_s.data(), x_counts.data(), events, fit)) continue;
    const double d = factorial * fit.q[order] / std::pow(fit.half_span_s, order);
    sum_squares += d * d;
  }
  return std::sqrt(sum_squares);
}

// x^power for a small whole power, by multiplication.
double power_of(double x, std::uint32_t power) {
  double result = 1.0;
  for (std::uint32_t j = 0; j < power; ++j) result *= x;
  return result;
}

}  // namespace

AutoSkip::AutoSkip(std::uint32_t fit_events, std::uint32_t order, const AutoSkipConfig& config)
    : intervals_(fit_events - 1),
      max_stride_(config.max_skip + 1),
      rule_order_(std::min(order, kMaxFitOrder - 1) + 1),
      derivative_events_(std::min(2 * fit_events - 1, kMaxFitEvents)),
      edge_variance_(config.edge_error_counts * config.edge_error_counts),
      max_window_s_(config.max_window_s) {
  derivative_noise_gain_ = derivative_events_ > rule_order_
                               ? derivative_noise_gain(derivative_events_, rule_order_)
                               : 0.0;
  const FitGains gains = fit_gains(fit_events, rule_order_ - 1);
  noise_gain_ = gains.noise;
  bias_gain_ = gains.bias;
}

EdgeErrorPattern::StrideVariances AutoSkip::edge_variances() const noexcept {
  // The configured ε until the events have shown what the encoder's errors are; then what
  // they show, for each class of stride (edge_error_pattern.hpp).
  if (!pattern_.ready()) return {edge_variance_, edge_variance_, edge_variance_};
  return pattern_.variances();
}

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
  const double scale = std::pow(fit.half_span_s, static_cast<double>(rule_order_));
  // What the edge errors alone put into the fitted derivative (its standard error), taken
  // off: a derivative below its own noise is no derivative. Without this, an encoder whose
  // errors are measured small follows the noise of x^(d), and the noise scales with the span
  // it is measured over, so the span chose itself (an ideal disc at constant speed wandered
  // over 13 strides).
  const double noise = kDerivativeSignificance * derivative_noise_gain_ *
                       std::sqrt(edge_variances().of(stride)) /
                       (scale * std::pow(2.0, rule_order_));
  derivative_ = std::max(std::fabs(factorial * fit.q[rule_order_] / scale) - noise, 0.0);
  derivative_valid_ = std::isfinite(derivative_);
}

double AutoSkip::span_s(const EventHistory& history, std::uint32_t stride,
                        double clock_hz) const noexcept {
  const std::size_t held = history.size();
  const std::size_t reach = std::size_t{intervals_} * stride;
  const std::int64_t newest = history.back(0).event.ticks;
  if (reach < held) {
    return static_cast<double>(wrapping_sub(newest, history.back(reach).event.ticks)) / clock_hz;
  }
  const double held_s =
      static_cast<double>(wrapping_sub(newest, history.back(held - 1).event.ticks)) / clock_hz;
  return held_s * static_cast<double>(reach) / static_cast<double>(held - 1);
}

double AutoSkip::cost(const EventHistory& history, std::uint32_t stride, double clock_hz,
                      const EdgeErrorPattern::StrideVariances& variances) const noexcept {
  const double span = span_s(history, stride, clock_hz);
  if (!(span > 0.0)) return HUGE_VAL;
  const double noise = noise_gain_ / span;
  const double model =
      derivative_valid_ ? bias_gain_ * derivative_ * power_of(span, rule_order_ - 1) : 0.0;
  return noise * noise * variances.of(stride) + model * model;
}

std::uint32_t AutoSkip::class_member_at_most(std::uint32_t stride, std::uint32_t limit) noexcept {
  if (stride <= limit) return stride;
  // The residue class of σ+1: odd, 2 mod 4 or 0 mod 4.
  const std::uint32_t step = stride % 2 == 1 ? 2u : 4u;
  const std::uint32_t first = stride % 2 == 1 ? 1u : stride % 4 == 2 ? 2u : 4u;
  if (limit < first) return 0;
  return first + step * ((limit - first) / step);
}

void AutoSkip::update_targets(const EventHistory& history, double clock_hz) noexcept {
  const EdgeErrorPattern::StrideVariances variances = edge_variances();
  const std::array<double, 3> variance_of{variances.odd, variances.two, variances.four};
  const std::size_t held = history.size();
  const EdgeEvent newest = history.back(0).event;
  const double held_ticks =
      static_cast<double>(wrapping_sub(newest.ticks, history.back(held - 1).event.ticks));
  for (std::size_t f = 0; f < families_.size(); ++f) {
    // T^(m+1) |x^(m+1)| = κ ε_F, within T_max (no derivative: straight or constant-
    // acceleration motion). Only here: pow costs more than the rest of the samples without
    // an event.
    FamilyTarget& family = families_[f];
    const double model_counts = noise_gain_ * std::sqrt(variance_of[f]) /
                                (std::sqrt(static_cast<double>(rule_order_ - 1)) * bias_gain_);
    family.span_s = max_window_s_;
    if (derivative_valid_ && derivative_ * std::pow(max_window_s_, rule_order_) > model_counts) {
      family.span_s = std::pow(model_counts / derivative_, 1.0 / rule_order_);
    }
    // Events in the last T before the newest event, counted in the history (binary search);
    // when the history does not reach back T, scaled from the time it does span. Back from
    // the newest event, not from the sample instant: K ends there, and counted from the
    // sample the stride fell while no event arrived (a turnaround), swapping K for a shorter
    // one that was extrapolated further (the π/4 sine: 1.20 → 0.81 times the best fixed σ).
    const double span_ticks = family.span_s * clock_hz;
    const std::int64_t since =
        wrapping_sub(newest.ticks, span_ticks < 0x1p62 ? static_cast<std::int64_t>(span_ticks)
                                                       : INT64_C(1) << 62);
    const std::size_t in_span = history.count_since(since);
    double events = static_cast<double>(in_span);
    if (in_span == held && held_ticks > 0.0) {
      events = std::min(events * span_ticks / held_ticks, 1e9);
    }
    // (n-1) strides of s events span T when (n-1) s + 1 events fall in it.
    family.stride = events > 1.0 ? (events - 1.0) / intervals_ : 0.0;
  }
}

std::uint32_t AutoSkip::update(const EventHistory& history, double clock_hz,
                               const EdgeCalibration* calibration) noexcept {
  pattern_.analyse_if_due(history, clock_hz, calibration);
  const std::size_t held = history.size();
  if (held < 2) {
    stride_ = 1;
    return 0;
  }
  const EdgeEvent newest = history.back(0).event;
  if (cached_stride_ != stride_ || newest.ticks != cached_newest_.ticks ||
      newest.edge != cached_newest_.edge) {
    estimate_derivative(history, clock_hz);
    update_targets(history, clock_hz);
    cached_stride_ = stride_;
    cached_newest_ = newest;
  }
  // At most doubling per update and falling at once: a noisy derivative at one stride could
  // ask for a much longer one, which measures differently again (a calibrated axis went
  // σ 3 → 11 → 3 → 19 → 3 in five samples). Within max_skip + 1, what the history holds
  // ((n-1) s + 1 entries) and, but for σ = 0, T_max.
  const std::size_t fits = (held - 1) / intervals_;
  const std::uint32_t limit = static_cast<std::uint32_t>(
      std::min<std::size_t>({max_stride_, fits > 0 ? fits : 1, std::size_t{2} * stride_}));
  const EdgeErrorPattern::StrideVariances variances = edge_variances();
  const double window_limit_s = max_window_s_ * (1.0 + kCostHysteresis);
  const auto allowed = [&](std::uint32_t stride) {
    return stride >= 1 && stride <= limit &&
           (stride == 1 || span_s(history, stride, clock_hz) <= window_limit_s);
  };
  // The candidates: in each class the largest stride whose K spans at most that class's
  // target T. The one above only where T is T_max (no jerk measured): with a jerk, the
  // derivative was measured over twice the current K's span, and a kink in the motion (the
  // end of an acceleration) shows less jerk the longer that span is, so a stride above the
  // target grew past a trapezoid's corners (0.80 → 1.23 times the best fixed σ, docs).
  std::uint32_t best = 1;
  double best_cost = cost(history, 1, clock_hz, variances);
  std::uint32_t best_family = 0;
  constexpr std::array<std::uint32_t, 3> kFirst{1, 2, 4};
  constexpr std::array<std::uint32_t, 3> kStep{2, 4, 4};
  for (std::uint32_t f = 0; f < 3; ++f) {
    const double wanted = families_[f].stride;
    std::uint32_t below = kFirst[f];
    if (wanted > kFirst[f]) {
      const double steps = std::floor((wanted - kFirst[f]) / kStep[f]);
      below = steps < 1e6 ? kFirst[f] + kStep[f] * static_cast<std::uint32_t>(steps) : 1'000'000;
    }
    const bool above = families_[f].span_s >= max_window_s_;
    for (std::uint32_t candidate : {below, above ? below + kStep[f] : below}) {
      const std::uint32_t stride = class_member_at_most(candidate, limit);
      if (stride == 0 || !allowed(stride)) continue;
      const double c = cost(history, stride, clock_hz, variances);
      if (c < best_cost) {
        best_cost = c;
        best = stride;
        best_family = f;
      }
    }
  }
  const bool keep = allowed(stride_) && !(best_cost * (1.0 + kCostHysteresis) <
                                          cost(history, stride_, clock_hz, variances));
  if (!keep) {
    stride_ = best;
    chosen_family_ = best_family;
  }
  return stride_ - 1;
}

}  // namespace edgestamp
