// Online edge calibration: where each of the 4 x lines edges of a revolution really is,
// learned from the motion itself, without a reference encoder.
//
// The paper (§5) cancels duty-cycle and phase errors by skipping to the same edge again, at
// the cost of a longer window. Here the errors are learned instead: a smooth polynomial
// through a run of consecutive events around one event, leaving that event out, says where
// its edge really is; the value is attributed to the edge (index = edge mod counts_per_rev)
// and averaged over the passes. The fit has one constant per edge type (A/B rising/falling),
// which takes up the duty-cycle and phase errors, so that its residual tests the motion's
// smoothness at any error size; edges not crossed yet get their type's mean. A second stage
// repeats the fit with the neighbours corrected by the first stage's table, which removes
// most of what the first fit's leakage left. A constant offset of all edges is unobservable:
// the table is kept at zero mean. Method, convergence and the file format:
// docs/time_stamping.md, "Online edge calibration".
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "event_history.hpp"

namespace edgestamp {

struct EdgeCalibrationConfig {
  std::int64_t counts_per_rev = 0;   // table size: edges per revolution (4 x lines)
  std::uint32_t window_events = 33;  // consecutive events in each learning fit (odd)
  std::uint32_t memory = 64;         // updates per edge after which old ones are forgotten
  // Events learned from per update at most. Each learning costs about 0.36 us (a 33-event
  // fit, and a 17-event one when that is no smooth motion): 4 bound a full FIFO's update to
  // 1.6 us while the table is learned, and fast motion, where the cap bites, crosses every
  // edge often enough (docs). Of them, at most kTrackingLearnsPerUpdate are for edges already
  // calibrated.
  std::uint32_t learns_per_update = 4;
};

class EdgeCalibration {
 public:
  static constexpr std::uint32_t kMaxWindowEvents = 129;
  // An edge counts as calibrated once it has been learned this many times.
  static constexpr std::uint32_t kMinUpdates = 8;
  // The shorter window tried when the full one is no smooth motion (see learn()), only when
  // at least this long: the fit has 8 terms.
  static constexpr std::uint32_t kMinFallbackEvents = 13;

  // Allocates the table, all edges unlearned.
  explicit EdgeCalibration(const EdgeCalibrationConfig& config);
  EdgeCalibration(const EdgeCalibration&) = delete;
  EdgeCalibration& operator=(const EdgeCalibration&) = delete;

  // Position of edge `edge` minus `edge`, in counts: add it to an event's edge before the fit.
  // An edge not learned yet gets the mean of the learned edges of its type (A rising, B
  // rising, A falling, B falling): duty-cycle and phase errors are the same on every line,
  // so one pass over a few lines already corrects most of a revolution.
  double offset_counts(std::int64_t edge) const noexcept {
    const std::size_t i = index(edge);
    return (updates_[i] > 0 ? table_counts_[i] : prior_counts_[type_of(i)]) - mean_counts_;
  }
  bool calibrated(std::int64_t edge) const noexcept { return updates_[index(edge)] >= kMinUpdates; }
  // offset_counts(edge) comes from learning: the edge's own or its type's (within the
  // line-spacing error, < 0.03 counts at the datasheet maxima, of the edge's own).
  bool learned(std::int64_t edge) const noexcept {
    const std::size_t i = index(edge);
    return updates_[i] > 0 || type_learned_[type_of(i)] > 0;
  }
  std::size_t calibrated_edges() const noexcept { return calibrated_edges_; }
  // Learnings that updated the table since construction (for tests and diagnostics).
  std::uint64_t learnings() const noexcept { return learnings_; }
  std::int64_t counts_per_rev() const noexcept {
    return static_cast<std::int64_t>(table_counts_.size());
  }

  // Learnings per update for an edge already calibrated (kMinUpdates): after 8 passes an
  // edge's entry moves by an eighth of a measurement's error at most, so keeping it up to date
  // needs far fewer learnings than learning it did, and a full FIFO every sample costs
  // 0.67 us instead of 1.6 once the table is learned (docs/benchmarks.md, "Issue 18").
  static constexpr std::uint32_t kTrackingLearnsPerUpdate = 1;

  // Starts an update's learning budget: config.learns_per_update learnings, of which
  // kTrackingLearnsPerUpdate for calibrated edges.
  void begin_update() noexcept {
    learns_left_ = learns_per_update_;
    tracking_left_ = kTrackingLearnsPerUpdate;
  }
  // One learning step for the middle one of the window_events newest history entries, when
  // they are consecutive events (reversals allowed) and a smooth motion fits them, or else
  // the window_events / 2 around the same middle do; within the update's budget (a call
  // without budget left does nothing). Real-time: at most two fits of O(window_events), no
  // allocation.
  void learn(const EventHistory& history, double clock_hz) noexcept {
    // Inline: a full FIFO calls this for every event, most of them past the budget. Every
    // edge calibrated and the tracking learning spent: nothing to learn in this update.
    if (learns_left_ == 0 || (tracking_left_ == 0 && calibrated_edges_ == table_counts_.size())) {
      return;
    }
    learn_within_budget(history, clock_hz);
  }

  // Something was learned since construction or the last from_text(): worth saving.
  bool learned_since_restore() const noexcept { return learned_since_restore_; }

  // The table as text (the file format of docs/time_stamping.md). Not real-time.
  std::string to_text() const;
  // Replaces the table by one to_text() wrote. Returns "" or a one-line reason naming the
  // line ("line 2: written for counts_per_rev 404, this axis has 400"); the table is then
  // unchanged. Not real-time.
  std::string from_text(const std::string& text);

 private:
  std::size_t index(std::int64_t edge) const noexcept {
    const auto size = static_cast<std::int64_t>(table_counts_.size());
    std::int64_t i = edge % size;
    if (i < 0) i += size;
    return static_cast<std::size_t>(i);
  }
  std::size_t type_of(std::size_t i) const noexcept { return i & (types_ - 1); }  // 4 or 1
  void learn_within_budget(const EventHistory& history, double clock_hz) noexcept;
  enum class Outcome { kLearned, kNotSmooth, kUnusable };
  // One fit through the w history entries from back(newest) on, for the middle one.
  Outcome learn_window(const EventHistory& history, double clock_hz, std::uint32_t newest,
                       std::uint32_t w) noexcept;
  void update_prior() noexcept;

  std::vector<double> table_counts_;  // offsets before the zero-mean shift
  std::vector<double> first_counts_;  // first-stage estimates, (I - L) o (see learn())
  std::vector<std::uint32_t> updates_;
  // Per edge type (index mod types_): learned edges, the sum of their table entries, all
  // edges, and the value for edges not learned yet. One type when counts_per_rev is not a
  // multiple of 4 (no quadrature structure to use).
  std::size_t types_ = 4;
  std::array<std::size_t, 4> type_learned_{};
  std::array<double, 4> type_sum_counts_{};
  std::array<std::size_t, 4> type_edges_{};
  std::array<double, 4> prior_counts_{};
  double mean_counts_ = 0.0;  // of the applied table (learned entries and priors)
  std::size_t calibrated_edges_ = 0;
  std::uint64_t learnings_ = 0;
  std::uint32_t window_events_;
  std::uint32_t memory_;
  // The update's budget (begin_update()): without it a full FIFO would spend 55 us of a
  // control period on calibration alone.
  std::uint32_t learns_per_update_;
  std::uint32_t learns_left_ = 0;
  std::uint32_t tracking_left_ = 0;
  bool learned_since_restore_ = false;
};

}  // namespace edgestamp
