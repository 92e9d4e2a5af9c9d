// skip: auto. The paper fixes σ per experiment and finds the best σ growing with the
// amplitude (Fig. 10, §5): what matters is the time T the n events span. Edge errors give a
// velocity error that falls as 1/T, the model error of the order-m fit grows as T^m times
// the next derivative x^(m+1) (the jerk for m = 2), so the best T depends on the motion, not
// on the event rate alone. Every sample, σ is chosen from an online estimate of x^(m+1)
// (docs/time_stamping.md, "Automatic skip"), preferring σ+1 a multiple of 4 (every event of K
// then is the same edge of the same channel, which cancels duty-cycle and phase errors, §5),
// within [0, max_skip].
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "edgestamp/estimator.hpp"
#include "event_history.hpp"
#include "polynomial_fit.hpp"

namespace edgestamp {

struct AutoSkipConfig {
  // ε: the RMS position error of one event, counts. 0.15: between a HEDS-5540's typical
  // (0.042 counts RMS) and datasheet maxima (0.19); the best single value on the suite (docs).
  double edge_error_counts = 0.15;
  // The default with calibrate: true, where the table's error is what is left (docs).
  static constexpr double kCalibratedEdgeErrorCounts = 0.005;
  double max_window_s = 0.25;   // T_max: the longest span, for motion without jerk
  std::uint32_t max_skip = 63;  // largest σ
};

// K under automatic skip: the newest event, then every (σ+1)-th entry before it (§4.2: the
// newest measurement is always used). Selecting newest-first from the raw history lets σ
// change from one sample to the next; with σ+1 a multiple of 4 every event of K, the newest
// included, is the same edge type. Placeholders for lost events are passed over.
class StrideSelection {
 public:
  void select(const EventHistory& history, std::uint32_t stride, std::uint32_t events) noexcept {
    count_ = 0;
    for (std::size_t i = 0; i < history.size() && count_ < events; i += stride) {
      const EventHistory::Entry& entry = history.back(i);
      if (!entry.lost) events_[count_++] = entry.event;
    }
  }
  std::uint32_t size() const noexcept { return count_; }
  const EdgeEvent& operator[](std::uint32_t i) const noexcept { return events_[i]; }

 private:
  std::array<EdgeEvent, kMaxFitEvents> events_{};
  std::uint32_t count_ = 0;
};

class AutoSkip {
 public:
  // A new stride must be wanted by this relative margin before it replaces the current one,
  // so that a motion sitting on a boundary does not switch σ every sample. Not more: the
  // derivative is measured at the current stride, and with 25 % a 1 Hz π sine stayed at
  // σ+1 = 20 instead of 12 on one half-cycle (+46 % error at ε = 0.24, docs).
  static constexpr double kHysteresis = 0.15;

  AutoSkip() = default;
  // fit_events n and order m of K (order 4 chooses as order 3: no fifth-order fit).
  AutoSkip(std::uint32_t fit_events, std::uint32_t order, const AutoSkipConfig& config);

  void reset() noexcept {
    stride_ = 1;
    target_span_s_ = max_window_s_;
    derivative_valid_ = false;
    cached_stride_ = 0;
  }

  // σ for the next sample from the events held: O(n) work (one fit of order m + 1 through
  // at most 2n - 1 events, only when a new event arrived, and a binary search). It depends on
  // the events only, not on the sample instant (update() in auto_skip.cpp says why).
  std::uint32_t update(const EventHistory& history, double clock_hz) noexcept;

  // The stride for a wanted (n-1)-interval count per stride, with hysteresis, and capped
  // to what the history holds ((n-1) s + 1 entries). Returns σ.
  std::uint32_t settle(double wanted, std::size_t available) noexcept {
    const std::uint32_t up = quantize(wanted / (1.0 + kHysteresis));
    const std::uint32_t down = quantize(wanted * (1.0 + kHysteresis));
    if (up > stride_) stride_ = std::min(up, quantize(2.0 * stride_));
    if (down < stride_) stride_ = down;
    const std::size_t fits = available > 1 ? (available - 1) / intervals_ : 1;
    if (stride_ > fits) stride_ = quantize(static_cast<double>(fits));
    return stride_ - 1;
  }

  std::uint32_t skip() const noexcept { return stride_ - 1; }
  // The last target span T, s, and |x^(m+1)| estimate, counts/s^(m+1) (for tests and tools).
  double target_span_s() const noexcept { return target_span_s_; }
  double derivative() const noexcept { return derivative_valid_ ? derivative_ : 0.0; }

  // The allowed stride (σ+1) nearest below `wanted`: 1, 2, then multiples of 4 only, capped
  // at max_skip + 1 (at its multiple of 4 below when max_skip + 1 >= 4). Not 3: it puts all
  // four edge types into K as 1 does, over a longer span, where 2 keeps one channel (phase
  // errors cancel). Dropping 3 took the suite's 5 Hz sine and chirp from 1.25 and 1.13 to
  // 1.18 and 1.06 times the best fixed σ (ε = 0.16).
  std::uint32_t quantize(double wanted) const noexcept {
    std::uint32_t cap = max_stride_;
    if (cap >= 4) cap -= cap % 4;
    if (!(wanted < static_cast<double>(cap))) return cap;
    if (wanted < 4.0) return wanted < 2.0 ? 1u : 2u;
    return 4u * static_cast<std::uint32_t>(wanted / 4.0);
  }

 private:
  void estimate_derivative(const EventHistory& history, double clock_hz) noexcept;

  std::uint32_t intervals_ = 1;          // n - 1
  std::uint32_t max_stride_ = 1;         // max_skip + 1
  std::uint32_t rule_order_ = 1;         // d = m + 1: the derivative that sets the model error
  std::uint32_t derivative_events_ = 3;  // 2n - 1 (at most kMaxFitEvents)
  double model_counts_ = 1.0;            // κ ε: T^d |x^(d)| at the optimum, counts
  double max_window_s_ = 0.25;
  double max_window_power_ = 1.0;  // max_window_s^d
  std::uint32_t stride_ = 1;       // σ + 1 in effect
  double target_span_s_ = 0.0;
  // The derivative's fit, kept until a new event arrives or the stride changes.
  bool derivative_valid_ = false;
  double derivative_ = 0.0;
  EdgeEvent cached_newest_{};
  std::uint32_t cached_stride_ = 0;
  StrideSelection window_;
};

}  // namespace edgestamp
