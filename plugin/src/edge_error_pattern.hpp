// How much of the edge error repeats every second and every fourth edge, measured online from
// the events themselves, for skip: auto. An incremental encoder's edges come in four types
// (A rising, B rising, A falling, B falling: edge c is of type c mod 4). The A/B phase error
// moves the B edges against the A edges, a pattern of period 2; the duty-cycle errors move the
// falling edges against the rising ones, of period 4; what differs from line to line is random.
// A stride σ+1 cancels a periodic component whose period divides it (§5 of the paper): 2
// cancels the phase error, multiples of 4 every periodic one. Which one dominates is a property
// of the encoder nobody told us, so it is measured: residuals of a smooth fit through the newest
// 16 consecutive events, grouped by edge type (docs/time_stamping.md, "Automatic skip").
#pragma once

#include <array>
#include <cstdint>

#include "edge_calibration.hpp"
#include "event_history.hpp"

namespace edgestamp {

class EdgeErrorPattern {
 public:
  // Consecutive events per analysis: four of each type on a motion in one direction.
  static constexpr std::uint32_t kWindowEvents = 16;
  // New events between analyses: the window moves by one cycle of the four types.
  static constexpr std::uint32_t kEventsPerAnalysis = 4;
  // Analyses kept: the pattern is the median of each quantity over the last 9 (about 36
  // events). A median, not a mean: a window across a dwell or a jerk the fit cannot follow
  // gives a residual a hundred times the disc's, a few analyses in a row.
  static constexpr std::uint32_t kKept = 9;
  // Analyses before the pattern is trusted.
  static constexpr std::uint32_t kReadyAnalyses = 5;

  // Edge-error variances of a K made with a stride of each residue class, counts².
  struct StrideVariances {
    double odd;   // σ+1 odd: every edge type in K, every periodic component left
    double two;   // σ+1 = 2 mod 4: one channel, the phase (period 2) error cancelled
    double four;  // σ+1 = 0 mod 4: one edge type, every periodic component cancelled
    double of(std::uint32_t stride) const noexcept {
      return stride % 2 == 1 ? odd : stride % 4 == 2 ? two : four;
    }
  };

  void reset() noexcept {
    events_since_ = 0;
    analyses_ = 0;
    next_ = 0;
    median_ = {};
  }

  // Counts an accepted event (after it is in the history).
  void count_event() noexcept { ++events_since_; }
  // Analyses the newest window when kEventsPerAnalysis events have arrived since the last
  // analysis: at most once per update, so that a full FIFO costs one analysis, not sixteen.
  // With a calibration table, the corrected positions: what is left of the errors is what K
  // sees.
  void analyse_if_due(const EventHistory& history, double clock_hz,
                      const EdgeCalibration* calibration) noexcept;
  // Both: an event, then an analysis if due (one event per call; for tests and tools).
  void observe(const EventHistory& history, double clock_hz,
               const EdgeCalibration* calibration) noexcept {
    count_event();
    analyse_if_due(history, clock_hz, calibration);
  }

  bool ready() const noexcept { return analyses_ >= kReadyAnalyses; }
  std::uint32_t analyses() const noexcept { return analyses_; }
  StrideVariances variances() const noexcept;

 private:
  // What one analysis measures: the variance within each edge type (the random part), the
  // mean square of the four types' mean offsets (every periodic part) and its period-4 part.
  struct Analysis {
    double within = 0.0;
    double periodic = 0.0;
    double period4 = 0.0;
  };

  bool analyse(const EventHistory& history, double clock_hz, const EdgeCalibration* calibration,
               Analysis& out) const noexcept;

  std::uint32_t events_since_ = 0;
  std::uint32_t analyses_ = 0;  // held in kept_, up to kKept
  std::uint32_t next_ = 0;      // where the next analysis goes in kept_
  std::array<Analysis, kKept> kept_{};
  Analysis median_{};
};

}  // namespace edgestamp
