// An event-driven Kalman filter on the time-stamped edges (issue 17): every accepted edge is
// a position measurement at its own capture time, a bank of white-jerk models mixed by their
// innovations (jerk_filter_bank.hpp) carries position, velocity and acceleration between
// edges, and at each sample the counter's interval [c, c + 1) constrains the prediction.
// Design and numbers: docs/estimators.md, "Event-driven Kalman filter".
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "edge_calibration.hpp"
#include "edgestamp/estimator.hpp"
#include "event_history.hpp"
#include "jerk_filter_bank.hpp"

namespace edgestamp {

struct EdgeKalmanConfig {
  double edge_error_counts = 0.05;        // RMS edge error (start of the adapted one)
  double calibrated_error_counts = 0.02;  // not adapted: RMS error of a calibrated edge
  double time_error_ticks = 0.5;          // RMS time-stamp error (quantisation, jitter)
  double q_min = 1.0;                     // lowest jerk spectral density, counts^2/s^5
  double q_max = 1e14;                    // highest
  std::uint32_t models = 12;              // q levels between them
  double switch_s = 1.0;                  // mean time the motion keeps one jerk level
  double max_gap_s = 1.0;                 // no edge for this long: start again at rest
  bool adapt_edge_error = true;           // edge variance from the innovations
  bool calibrate = true;                  // learn edge offsets (edge_calibration.hpp)
  EdgeCalibrationConfig calibration{};
};

class EdgeKalmanEstimator final : public Estimator {
 public:
  // The config must already be validated (see strategy_registry.cpp).
  EdgeKalmanEstimator(const Axis& axis, const EdgeKalmanConfig& config);

  void reset() noexcept override;
  Estimate update(const Sample& sample) noexcept override;

  std::string learned_state() const override;
  std::string restore_state(const std::string& state) override;

  const JerkFilterBank& bank() const { return bank_; }

 private:
  void take_event_stream(const Sample& sample, std::uint32_t event_count, Estimate& out,
                         std::uint32_t& status) noexcept;
  void take_register_file(const Sample& sample, std::uint32_t event_count, Estimate& out,
                          std::uint32_t& status) noexcept;
  // Takes the edge `edge` crossed at `ticks` (already validated): fused into the bank when
  // `fuse` (or when the bank must start on it), learned from when `learn`.
  void measure_edge(std::int64_t edge, std::int64_t ticks, bool learn, bool fuse) noexcept;
  // Follows the turns the bank predicts between edges (velocity: the bank's, predicted to
  // the sample; since_edge_s: since the newest edge) and learns from each whether it was a
  // reversal or a stop. True when this one is to be taken as a stop: the axis's recent
  // predicted turns were stops (a point-to-point move's end, where the white-jerk bank
  // carries the deceleration on through zero).
  bool held_as_stop(double velocity, double since_edge_s) noexcept;
  // The estimate at the sample instant: predicted, constrained to the count interval.
  void estimate_at(const Sample& sample, Estimate& out, std::uint32_t& status) noexcept;
  // The learned offset of an edge, or 0 when it is not plausible (see kMaxOffsetCounts).
  double offset_counts(std::int64_t edge) const noexcept;
  // Variance of an edge's position [counts^2]: the table's accuracy once it has calibrated
  // the edge, the uncalibrated edge error before.
  double edge_variance(std::int64_t edge) const noexcept;
  // Position of edge `edge` relative to base_edge_, with its learned offset.
  double edge_position(std::int64_t edge) const noexcept;
  // Starts the bank at rest on `edge`; `gap` s since the previous edge (0 for the first).
  void start_bank(std::int64_t edge, std::int64_t ticks, double gap) noexcept;

  Axis axis_;
  EdgeKalmanConfig config_;
  JerkFilterBank bank_;
  EventHistory history_;  // consecutive events for the calibration's fits
  std::unique_ptr<EdgeCalibration> calibration_;
  bool interacted_ = false;  // the bank's IMM interaction ran in this update

  bool started_ = false;
  bool have_edge_ = false;
  bool contradicted_ = false;
  // |a| of the bank when the prediction left the count interval since the newest edge.
  double contradicted_acceleration_ = 0.0;
  // Turns predicted since the newest edge, and what became of them (held_as_stop()).
  int direction_ = 0;     // +1 / -1: the newest edge was crossed going up / down; 0 unknown
  bool aligned_ = false;  // the prediction went the newest edge's way since it
  bool turned_ = false;   // and then through zero
  bool stop_declared_ = false;
  double turn_after_s_ = 0.0;  // since the newest edge, when it turned
  // Recent turns were reversals (1) or stops (0); held below 0.5. It starts undecided: the
  // first turn is not held, and one stop holds the next (starting at 1, two were needed:
  // both suites and two more error seeds were better at 0.5).
  double turn_belief_ = 0.5;
  std::int64_t last_sample_ticks_ = 0;
  std::int64_t last_count_ = 0;        // counter value after the newest accepted event
  std::int64_t last_event_ticks_ = 0;  // time of the newest accepted edge
  std::int64_t filter_ticks_ = 0;      // the instant the bank's state is at
  // Positions in the bank are counts relative to this edge, so that a double keeps a 64-bit
  // count's resolution; moved when the axis has gone kRebaseCounts away.
  std::int64_t base_edge_ = 0;
  std::uint64_t edges_seen_ = 0;
  bool adapt_ = true;    // edge variance from the innovations (config_.adapt_edge_error)
  double r_edge_ = 0.0;  // its running estimate [counts^2]
  Estimate last_estimate_{};
};

}  // namespace edgestamp
