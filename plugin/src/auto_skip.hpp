// skip: auto. The paper fixes σ per experiment and finds the best σ growing with the
// amplitude (Fig. 10, §5): what matters is the time the n events span, (n-1)(σ+1) / rate.
// Here σ is chosen every sample from the recent event rate r so that the window spans
// window_s (1000/r)^(1/3) seconds (window_s at 1000 events/s), preferring σ+1 a multiple of 4
// (every event of K then is the same edge of the same channel, which cancels duty-cycle and phase
// errors, §5), within [0, max_skip].
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "edgestamp/estimator.hpp"
#include "event_history.hpp"

namespace edgestamp {

struct AutoSkipConfig {
  double window_s = 0.055;      // span of the fit window at 1000 events/s (docs)
  std::uint32_t max_skip = 63;  // largest σ
};

class AutoSkip {
 public:
  // A new stride must be wanted by this relative margin before it replaces the current one,
  // so that a rate sitting on a boundary does not switch σ every sample.
  static constexpr double kHysteresis = 0.25;
  // The rate at which the window spans exactly window_s (events per second).
  static constexpr double kReferenceRateHz = 1000.0;

  AutoSkip() = default;
  AutoSkip(std::uint32_t fit_events, const AutoSkipConfig& config)
      : intervals_(fit_events - 1),
        max_stride_(config.max_skip + 1),
        reference_cbrt_(std::cbrt(kReferenceRateHz * config.window_s)) {}

  void reset() noexcept { stride_ = 1; }

  // events_in_window: events within window_s before the sample instant, which is the
  // recent rate r = events_in_window / window_s; available: history entries held. Returns σ.
  std::uint32_t update(double events_in_window, std::size_t available) noexcept {
    // The window the fit should span is T = window_s (r_ref / r)^(1/3): the velocity error
    // from edge errors falls as 1/T, the model error of an order-m fit extrapolated to the
    // sample grows with T^m times the next derivative, and for the paper's sines that
    // derivative grows with the speed (docs/time_stamping.md, "Automatic skip"). In events:
    // r T = N^(2/3) (r_ref window_s)^(1/3) with N = r window_s.
    const double span_events = std::cbrt(events_in_window * events_in_window) * reference_cbrt_;
    // (n-1) strides of s events span the window when (n-1) s + 1 events fall in it.
    const double wanted = span_events > 1.0 ? (span_events - 1.0) / intervals_ : 0.0;
    const std::uint32_t up = quantize(wanted / (1.0 + kHysteresis));
    const std::uint32_t down = quantize(wanted * (1.0 + kHysteresis));
    if (up > stride_) stride_ = up;
    if (down < stride_) stride_ = down;
    // K must fit in what the history holds: (n-1) s + 1 entries.
    const std::size_t fits = available > 1 ? (available - 1) / intervals_ : 1;
    if (stride_ > fits) stride_ = quantize(static_cast<double>(fits));
    return stride_ - 1;
  }

  std::uint32_t skip() const noexcept { return stride_ - 1; }

  // The allowed stride (σ+1) nearest below `wanted`: 1, 2, 3, then multiples of 4 only,
  // capped at max_skip + 1 (at its multiple of 4 below when max_skip + 1 >= 4).
  std::uint32_t quantize(double wanted) const noexcept {
    std::uint32_t cap = max_stride_;
    if (cap >= 4) cap -= cap % 4;
    if (!(wanted < static_cast<double>(cap))) return cap;
    if (wanted < 4.0) return wanted < 1.0 ? 1u : static_cast<std::uint32_t>(wanted);
    return 4u * static_cast<std::uint32_t>(wanted / 4.0);
  }

 private:
  std::uint32_t intervals_ = 1;   // n - 1
  std::uint32_t max_stride_ = 1;  // max_skip + 1
  double reference_cbrt_ = 1.0;   // (r_ref window_s)^(1/3)
  std::uint32_t stride_ = 1;      // σ + 1 in effect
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

}  // namespace edgestamp
