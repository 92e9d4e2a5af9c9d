// skip: auto. The paper fixes σ per experiment and finds the best σ growing with the
// amplitude (Fig. 10, §5): what matters is the time T the n events span. Edge errors give a
// velocity error that falls as 1/T, the model error of the order-m fit grows as T^m times
// the next derivative x^(m+1) (the jerk for m = 2), so the best T depends on the motion, not
// on the event rate alone. Which strides cancel the encoder's periodic edge errors (2: the
// A/B phase error, multiples of 4: every periodic one) depends on the encoder, so that is
// measured from the events too (edge_error_pattern.hpp). Every sample σ is the stride, within
// [0, max_skip], whose predicted velocity error is lowest (docs/time_stamping.md,
// "Automatic skip").
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "edge_error_pattern.hpp"
#include "edgestamp/estimator.hpp"
#include "event_history.hpp"
#include "polynomial_fit.hpp"

namespace edgestamp {

struct AutoSkipConfig {
  // ε: the RMS position error of one event, counts, used until the edge-error pattern is
  // measured (about 36 events; edge_error_pattern.hpp). 0.15: between a HEDS-5540's typical
  // (0.042 counts RMS) and datasheet maxima (0.19), the rule's tuned value before the errors
  // were measured (docs).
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
  // A new stride must promise this much less squared velocity error than the current one
  // before it replaces it, so that a motion sitting on a boundary does not switch σ every
  // sample. 8 %: what a span 15 % off the optimum costs (the old rule's hysteresis on the span,
  // which more than that held a 1 Hz π sine at σ+1 = 20 instead of 12, docs).
  static constexpr double kCostHysteresis = 0.08;
  // Standard errors of the fitted x^(m+1) taken off it: about 2 % of pure noise is left.
  static constexpr double kDerivativeSignificance = 3.0;

  AutoSkip() = default;
  // fit_events n and order m of K (order 4 chooses as order 3: no fifth-order fit).
  AutoSkip(std::uint32_t fit_events, std::uint32_t order, const AutoSkipConfig& config);

  void reset() noexcept {
    stride_ = 1;
    derivative_valid_ = false;
    cached_stride_ = 0;
    pattern_.reset();
    for (FamilyTarget& family : families_) family = FamilyTarget{};
    chosen_family_ = 0;
  }

  // Every accepted event, once it is in `history`: the edge-error pattern is measured from
  // them (edge_error_pattern.hpp), at the next update().
  void count_event() noexcept { pattern_.count_event(); }

  // σ for the next sample from the events held: O(n) work (one fit of order m + 1 through
  // at most 2n - 1 events and three binary searches, only when a new event arrived, then at
  // most seven candidate strides). It depends on the events only, not on the sample instant
  // (update() in auto_skip.cpp says why).
  // With a calibration table, the pattern is measured on corrected positions.
  std::uint32_t update(const EventHistory& history, double clock_hz,
                       const EdgeCalibration* calibration = nullptr) noexcept;

  std::uint32_t skip() const noexcept { return stride_ - 1; }
  // The target span T of the chosen stride's residue class, s, and the |x^(m+1)| estimate,
  // counts/s^(m+1) (for tests and tools).
  double target_span_s() const noexcept { return families_[chosen_family_].span_s; }
  double derivative() const noexcept { return derivative_valid_ ? derivative_ : 0.0; }
  // The edge errors each residue class of σ+1 would leave in K, counts², as the rule uses
  // them: the configured ε² for odd strides, the others scaled by what the events show.
  EdgeErrorPattern::StrideVariances edge_variances() const noexcept;
  const EdgeErrorPattern& pattern() const noexcept { return pattern_; }

 private:
  // Per residue class of σ+1 (odd, 2 mod 4, 0 mod 4): where its cost is lowest.
  struct FamilyTarget {
    double span_s = 0.0;  // T with (g ε_F / T)² + (b x^(m+1) T^m)² smallest, <= max_window_s
    double stride = 0.0;  // the stride (not yet of the class) whose K spans it
  };

  void estimate_derivative(const EventHistory& history, double clock_hz) noexcept;
  void update_targets(const EventHistory& history, double clock_hz) noexcept;
  // T of K at `stride` (its newest to its oldest event), s; scaled from the history's span
  // when it does not reach back that far.
  double span_s(const EventHistory& history, std::uint32_t stride, double clock_hz) const noexcept;
  // The predicted squared velocity error of K at `stride`, (counts/s)².
  double cost(const EventHistory& history, std::uint32_t stride, double clock_hz,
              const EdgeErrorPattern::StrideVariances& variances) const noexcept;
  // The largest stride of `stride`'s residue class at or below `limit`, 0 if none.
  static std::uint32_t class_member_at_most(std::uint32_t stride, std::uint32_t limit) noexcept;

  std::uint32_t intervals_ = 1;          // n - 1
  std::uint32_t max_stride_ = 1;         // max_skip + 1
  std::uint32_t rule_order_ = 1;         // d = m + 1: the derivative that sets the model error
  std::uint32_t derivative_events_ = 3;  // 2n - 1 (at most kMaxFitEvents)
  double noise_gain_ = 1.0;              // g: velocity error per unit edge error, T = 1
  double bias_gain_ = 0.0;               // b: velocity error per unit x^(m+1), T = 1
  double derivative_noise_gain_ = 0.0;   // x^(m+1)'s standard error per unit edge error, T = 1
  double edge_variance_ = 0.0225;        // ε², the configured edge error of an odd stride
  double max_window_s_ = 0.25;
  std::uint32_t stride_ = 1;  // σ + 1 in effect
  // The derivative's fit, kept until a new event arrives or the stride changes.
  bool derivative_valid_ = false;
  double derivative_ = 0.0;
  EdgeEvent cached_newest_{};
  std::uint32_t cached_stride_ = 0;
  std::array<FamilyTarget, 3> families_{};
  std::uint32_t chosen_family_ = 0;
  EdgeErrorPattern pattern_;
  StrideSelection window_;
};

}  // namespace edgestamp
