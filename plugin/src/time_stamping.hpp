// Time stamping with skip (Merry, van de Molengraft, Steinbuch, Mechatronics 2010): a
// least-squares polynomial through the last n selected events, extrapolated to the sample.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>

#include "auto_skip.hpp"
#include "edge_calibration.hpp"
#include "edgestamp/estimator.hpp"
#include "edgestamp/internal/skip_event_window.hpp"
#include "event_history.hpp"
#include "fit_window.hpp"
#include "polynomial_fit.hpp"
#include "sliding_fit.hpp"

namespace edgestamp {

struct TimeStampingConfig {
  std::uint32_t events = 5;  // n, events in the fit
  std::uint32_t order = 2;   // m, polynomial order
  std::uint32_t skip = 0;    // sigma, events skipped between stored events
  bool auto_skip = false;    // skip: auto, sigma chosen every sample (auto_skip.hpp)
  AutoSkipConfig auto_skip_config{};
  bool calibrate = false;  // learn and correct edge positions (edge_calibration.hpp)
  EdgeCalibrationConfig calibration{};
  // Fit the event stream's K from its power sums (sliding_fit.hpp), within 1e-12 of
  // polynomial_fit.hpp's fit; false: polynomial_fit.hpp for every K, bit for bit as before
  // issue 18 (the tests compare the two; not a config key).
  bool power_sums = true;
};

class TimeStampingEstimator final : public Estimator {
 public:
  // The config must already be validated (see strategy_registry.cpp).
  TimeStampingEstimator(const Axis& axis, const TimeStampingConfig& config);

  void reset() noexcept override;
  Estimate update(const Sample& sample) noexcept override;

  // With calibrate: the edge table as text, when something was learned since creation or
  // restore_state() (the host keeps it in calibration_file).
  std::string learned_state() const override;
  std::string restore_state(const std::string& state) override;

  // The learned edge table, or null without calibrate (for tests and tools).
  const EdgeCalibration* calibration() const { return calibration_.get(); }

 private:
  // K as a card that applies skip itself delivers it: its registers, newest first.
  struct RegisterFileView {
    const Event* newest;
    std::uint32_t count;
    std::uint32_t size() const { return count; }
    EdgeEvent operator[](std::uint32_t i) const {
      const Event& e = newest[-static_cast<std::ptrdiff_t>(i)];
      return {e.ticks, e.count};  // register files carry the edge crossed
    }
  };

  // Every event since the previous sample through eq. (5) into window_.
  void take_event_stream(const Sample& sample, std::uint32_t event_count, Estimate& out,
                         std::uint32_t& status);
  RegisterFileView take_register_file(const Sample& sample, std::uint32_t event_count,
                                      Estimate& out, std::uint32_t& status);
  // Turns one raw event into the edge it crossed; false if the event is unusable.
  bool accept_event(const Event& event, bool after_lost_events, std::uint32_t& status);
  // skip: auto: sigma from the motion (auto_skip.hpp), and K selected with it into auto_k_.
  std::uint32_t select_auto_skip();
  double offset_counts(std::int64_t edge) const {
    return calibration_ != nullptr ? calibration_->offset_counts(edge) : 0.0;
  }
  // Fit through K, falling back to fewer events / lower order while warming up.
  template <typename EventSet>
  void estimate_from(const EventSet& k_set, std::int64_t sample_ticks, Estimate& out,
                     std::uint32_t& status);
  template <typename EventSet>
  void refit(const EventSet& k_set, std::uint32_t available);
  // Whether K is fitted from the power sums (sliding_fit.hpp): window_'s K or a register
  // file, uncalibrated. Auto skip's K, calibrated ones and power_sums: false are fitted by
  // polynomial_fit.hpp, bit for bit as before issue 18.
  template <typename EventSet>
  bool fits_by_sums(const EventSet& k_set) const;
  // The power sums of K: slid along window_'s journal when they follow it, else accumulated.
  template <typename EventSet>
  bool take_sums(const EventSet& k_set, std::uint32_t available);
  template <typename EventSet>
  bool accumulate_sums(const EventSet& k_set, std::uint32_t available);
  // polynomial_fit.hpp's fit of K into fit_.reference, as before issue 18.
  template <typename EventSet>
  bool fit_reference(const EventSet& k_set, std::uint32_t available, std::uint32_t order);
  // Clamps the position to the counter's interval and, once the fit has left it since the
  // newest edge, bounds velocity and acceleration as at a standstill (estimate_guard.hpp).
  void bound_to_count_interval(std::int64_t sample_ticks, std::int64_t sample_count, Estimate& out,
                               std::uint32_t& status);
  // How far outside the interval an extrapolation may go before it contradicts the counter:
  // as far as the interval's edges may be from where they are taken to be. Uncalibrated,
  // half a count (an edge further off would swap with its neighbour); calibrated, the
  // table's accuracy and the extrapolation's own error at a turnaround on an edge, where
  // 0.05 counts still contradicted smooth sines (docs/time_stamping.md, "Standstill").
  double interval_tolerance_counts(std::int64_t sample_count) const;
  static constexpr double kUncalibratedEdgeToleranceCounts = 0.5;
  static constexpr double kCalibratedEdgeToleranceCounts = 0.1;

  // K slides instead of being re-accumulated from this n on (below it, a full accumulation
  // of n events costs no more than the two events and the transform of a slide).
  static constexpr std::uint32_t kSlideMinEvents = 12;

  Axis axis_;
  TimeStampingConfig config_;
  FitWindow window_;  // K of the event stream (eq. (5)), as SkipEventWindow selects it
  SlidingFit sums_;
  bool slide_ = false;               // K of window_ slides (n >= kSlideMinEvents, no calibration)
  bool sums_follow_window_ = false;  // sums_ hold window_'s K as of its last clear_journal()
  EventHistory history_;             // raw accepted events, with auto skip or calibration only
  AutoSkip auto_skip_;
  StrideSelection auto_k_;
  std::uint32_t stride_ = 1;  // sigma + 1 of the K in use
  std::unique_ptr<EdgeCalibration> calibration_;
  bool started_ = false;
  std::int64_t last_sample_ticks_ = 0;
  std::int64_t last_count_ = 0;        // counter value after the newest accepted event
  std::int64_t last_event_ticks_ = 0;  // time of the newest accepted event
  bool have_event_ = false;
  // The fit left the count interval after the newest edge (at contradicted_event_ticks_).
  bool contradicted_ = false;
  std::int64_t contradicted_event_ticks_ = 0;
  Estimate last_estimate_{};

  // The fit of the current K, kept until K changes.
  struct FitCache {
    bool valid = false;
    EdgeEvent newest{};
    std::uint32_t size = 0;
    std::uint32_t stride = 0;
    bool calibrated = false;  // every event of K has a calibrated edge
    TickPolynomial polynomial;
    // A window too poorly conditioned for the power sums: polynomial_fit.hpp's fit instead.
    bool exact = false;
    FittedPolynomial reference;
  };
  FitCache fit_;
};

}  // namespace edgestamp
