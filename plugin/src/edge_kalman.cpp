#include "edge_kalman.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "estimate_guard.hpp"

namespace edgestamp {

namespace {

// Re-base when the axis is this far from the reference edge: 2^20 counts keep 2^-32 counts
// of a double's 52-bit mantissa, far below any edge error.
constexpr std::int64_t kRebaseCounts = std::int64_t{1} << 20;
// Prior spread of velocity and acceleration at the first edge [counts/s, counts/s^2]: wide
// enough for 10^4 counts a revolution at 10 rev/s, so that the next edges decide.
constexpr double kStartVelocitySd = 1e5;
constexpr double kStartAccelerationSd = 1e7;
// Edges before the estimate stops warming up: two give a velocity, three an acceleration.
constexpr std::uint64_t kWarmEdges = 3;
// The interval is applied to the bank when a model's position is beyond a bound.
constexpr double kBindingSigmas = 0.0;
// The interval's bounds are widened by this many edge-error standard deviations before they
// constrain the bank: an edge may come a little later than where the prediction puts it, and
// truncating a high-q model at every sample where its prediction grazes the bound cost 24x
// its unconstrained error on an ideal-encoder sine (0.33 -> 7.9 counts/s at q = 1e10).
constexpr double kBoundSlackSd = 1.0;
constexpr std::uint32_t kMaxFusedEvents = 16;
constexpr double kReversalWidths = 4.0;
// Taken as stopped when no edge came for this many times the time a reversal inside the
// interval would take. 1.0 is the bound itself (sines fine, suite trapezoid 1.19x); at 0.7
// the bank's acceleration, a little high at a turnaround, cut the suite's sines 3-4x: 1.5
// keeps a margin (trapezoid 1.30x).
constexpr double kStopAfterReversals = 1.5;
// Turns (held_as_stop()): no edge within this many times the time from the newest edge to
// a predicted turn, and the turn was a stop, not a reversal.
constexpr double kStopAfterTurn = 3.0;
// The turn belief moves half way to each turn's outcome: from the undecided 0.5, one stop
// and the next turn is held as a stop, one reversal and it is not. 0.3 and 0.7 were worse on
// both suites.
constexpr double kTurnBeliefGain = 0.5;
// Covariance matching: edges averaged, and the range of the edge variance [counts^2] (0.003
// to 0.5 counts RMS).
constexpr double kAdaptEdges = 64.0;
constexpr double kMinEdgeVariance = 1e-5;
constexpr double kMaxEdgeVariance = 0.25;
constexpr double kAdaptClip = 9.0;

// Largest edge offset taken from the calibration table [counts]. The datasheet maxima of a
// HEDS-5540 (pulse width 30, cycle 5.5 degrees electrical) put an edge at most about 0.2
// counts off; on a 2-count dither the table learns +-0.5 (edges 0 and 1 both at 0.5: the
// learning fits span reversals), which cost this filter 2.6x its uncalibrated error. Such an
// entry is ignored and its edge treated as uncalibrated.
constexpr double kMaxOffsetCounts = 0.4;

}  // namespace

EdgeKalmanEstimator::EdgeKalmanEstimator(const Axis& axis, const EdgeKalmanConfig& config)
    : axis_(axis), config_(config) {
  bank_.configure(config_.q_min, config_.q_max, config_.models, config_.switch_s);
  adapt_ = config_.adapt_edge_error;
  if (config_.calibrate) {
    calibration_ = std::make_unique<EdgeCalibration>(config_.calibration);
    history_.configure(config_.calibration.window_events);
  }
}

void EdgeKalmanEstimator::reset() noexcept {
  history_.reset();  // the edge table is the encoder's, not the motion's: it is kept
  started_ = false;
  have_edge_ = false;
  contradicted_ = false;
  direction_ = 0;
  aligned_ = false;
  turned_ = false;
  stop_declared_ = false;
  turn_belief_ = 0.5;
  edges_seen_ = 0;
  last_estimate_ = Estimate{};
}

Estimate EdgeKalmanEstimator::update(const Sample& sample) noexcept {
  std::uint32_t status = 0;
  Estimate out{};
  if (calibration_ != nullptr) calibration_->begin_update();
  interacted_ = false;

  if (started_ && sample.sample_ticks <= last_sample_ticks_) {
    return hold_last(last_estimate_, sample);  // time did not advance
  }
  const SampleIntake in = take_in(sample);
  const std::uint32_t event_count = in.event_count;
  status |= in.status;
  out.events_rejected = in.rejected;

  if (!started_) {
    last_count_ = count_before_first_event(sample, event_count);
    started_ = true;
  }
  if (sample.overflow_count > 0) status |= status::kEventsLost;

  if ((sample.flags & EDGESTAMP_SAMPLE_REGISTER_FILE) != 0) {
    take_register_file(sample, event_count, out, status);
  } else {
    take_event_stream(sample, event_count, out, status);
  }
  bank_.commit();
  estimate_at(sample, out, status);
  if (edges_seen_ < kWarmEdges) status |= status::kWarmingUp;

  out.position *= axis_.rad_per_count;
  out.velocity *= axis_.rad_per_count;
  out.acceleration *= axis_.rad_per_count;
  last_sample_ticks_ = sample.sample_ticks;
  return finish_estimate(out, status, last_estimate_);
}

void EdgeKalmanEstimator::take_event_stream(const Sample& sample, std::uint32_t event_count,
                                            Estimate& out, std::uint32_t& status) noexcept {
  const bool lost = sample.overflow_count > 0;
  // A lost event costs this filter nothing but the information it carried: each edge is a
  // position on its own. The calibration's history must not join edges across the gap.
  if (lost && history_.capacity() > 0) history_.push_lost(sample.overflow_count);
  const std::uint32_t stride = (event_count + kMaxFusedEvents - 1) / kMaxFusedEvents;
  for (std::uint32_t i = 0; i < event_count; ++i) {
    const Event& event = sample.events[i];
    const std::int64_t step = wrapping_sub(event.count, last_count_);
    if (event.ticks > sample.sample_ticks || (have_edge_ && event.ticks < last_event_ticks_) ||
        step == 0) {
      ++out.events_rejected;  // in the future, time going backwards, or no transition
      continue;
    }
    if ((step > 1 || step < -1) && !(lost && i == 0)) status |= status::kBadInput;
    // The edge crossed: c-1 -> c and c -> c-1 both cross edge c (time_stamping.cpp).
    // At most kMaxFusedEvents a sample, evenly spread and always the newest: a full FIFO's
    // 64 edges of a fast axis say little more than 16 of them, at 4 times the cost.
    const bool fuse = (event_count - 1 - i) % stride == 0;
    direction_ = step > 0 ? 1 : -1;
    measure_edge(step > 0 ? event.count : wrapping_add(event.count, 1), event.ticks, true, fuse);
    last_count_ = event.count;
    ++out.events_used;
  }
  if (out.events_rejected > 0) status |= status::kBadInput;
  if (sample.sample_count != last_count_) {
    if (!lost) status |= status::kBadInput;  // events missing that the card did not report
    last_count_ = sample.sample_count;
  }
}

void EdgeKalmanEstimator::take_register_file(const Sample& sample, std::uint32_t event_count,
                                             Estimate& out, std::uint32_t& status) noexcept {
  // The card's registers come again every sample, each the edge crossed: the ones newer than
  // the newest fused edge are new measurements (edges sigma + 1 apart, as good as any). Not
  // learned from: the calibration needs consecutive edges.
  std::int64_t previous = std::numeric_limits<std::int64_t>::min();  // oldest first
  for (std::uint32_t i = 0; i < event_count; ++i) {
    const Event& event = sample.events[i];
    if (event.ticks > sample.sample_ticks || event.ticks < previous) {
      ++out.events_rejected;
      continue;
    }
    previous = event.ticks;
    if (have_edge_ && event.ticks <= last_event_ticks_) continue;  // fused already
    measure_edge(event.count, event.ticks, false, true);
    ++out.events_used;
  }
  if (out.events_rejected > 0) status |= status::kBadInput;
  out.skip = sample.card_skip;
  last_count_ = sample.sample_count;
}

double EdgeKalmanEstimator::offset_counts(std::int64_t edge) const noexcept {
  if (calibration_ == nullptr) return 0.0;
  const double offset = calibration_->offset_counts(edge);
  return std::fabs(offset) <= kMaxOffsetCounts ? offset : 0.0;
}

double EdgeKalmanEstimator::edge_variance(std::int64_t edge) const noexcept {
  if (adapt_) return r_edge_;
  const bool calibrated = calibration_ != nullptr && calibration_->calibrated(edge) &&
                          std::fabs(calibration_->offset_counts(edge)) <= kMaxOffsetCounts;
  const double sd = calibrated ? config_.calibrated_error_counts : config_.edge_error_counts;
  return sd * sd;
}

double EdgeKalmanEstimator::edge_position(std::int64_t edge) const noexcept {
  return static_cast<double>(wrapping_sub(edge, base_edge_)) + offset_counts(edge);
}

void EdgeKalmanEstimator::start_bank(std::int64_t edge, std::int64_t ticks, double gap) noexcept {
  base_edge_ = edge;
  double v_sd = kStartVelocitySd;
  double a_sd = kStartAccelerationSd;
  if (!have_edge_) {
    r_edge_ = config_.edge_error_counts * config_.edge_error_counts;
  } else if (gap > 0.0) {
    // After a gap of `gap` s without an edge the axis was at rest within the reversal-safe
    // standstill bound (estimate_at): a diffuse prior here made the next edges' velocity
    // 1 / (their spacing), 20x the error of not restarting on a trapezoid's dwell.
    v_sd = std::min(v_sd, kReversalWidths * kStandstillVelocityCounts / gap);
    a_sd = std::min(a_sd, kReversalWidths * kStandstillAccelerationCounts / (gap * gap));
  }
  bank_.start(edge_position(edge), edge_variance(edge), v_sd * v_sd, a_sd * a_sd);
  filter_ticks_ = ticks;
}

void EdgeKalmanEstimator::measure_edge(std::int64_t edge, std::int64_t ticks, bool learn,
                                       bool fuse) noexcept {
  const double dt = static_cast<double>(wrapping_sub(ticks, filter_ticks_)) / axis_.clock_hz;
  // The gap since the newest edge, not since the bank's instant (which the interval moves).
  const double gap = static_cast<double>(wrapping_sub(ticks, last_event_ticks_)) / axis_.clock_hz;
  if (!have_edge_ || gap > config_.max_gap_s || !bank_.finite()) {
    // First edge, or after a long standstill (the state says nothing of the motion now, and
    // q dt^5 would dwarf everything): start again at rest on this edge.
    start_bank(edge, ticks, gap);
    fuse = true;
  } else if (fuse) {
    if (wrapping_sub(edge, base_edge_) > kRebaseCounts ||
        wrapping_sub(edge, base_edge_) < -kRebaseCounts) {
      bank_.shift(static_cast<double>(wrapping_sub(edge, base_edge_)));
      base_edge_ = edge;
    }
    bank_.advance(dt, !interacted_);
    interacted_ = true;
    // The time stamp's error moves the edge by v * dt_err: r = r_edge + (v t_err / f)^2.
    const double v = bank_.combined()[1];
    const double time_error = v * config_.time_error_ticks / axis_.clock_hz;
    const double shown =
        bank_.measure(edge_position(edge), edge_variance(edge) + time_error * time_error);
    if (adapt_ && std::isfinite(shown)) {
      // Covariance matching on the innovations (Mehra, IEEE TAC 1972): the edge variance the
      // data shows, averaged over the last ~kAdaptEdges edges, replaces the configured one.
      // Without it, a configured error larger than the encoder's made every q level equally
      // likely on an ideal encoder (the IMM mixed in the lagging low-q models: 3.0 counts/s
      // on a sine where q = 1e10 alone has 0.33).
      // Clipped at kAdaptClip times the current estimate: a manoeuvre's innovations are the
      // model's lag, not the encoder's error, and must not blind the likelihoods to it.
      const double bounded = std::min(shown, kAdaptClip * r_edge_);
      r_edge_ += (std::clamp(bounded, kMinEdgeVariance, kMaxEdgeVariance) - r_edge_) / kAdaptEdges;
    }
  }
  if (fuse) {
    filter_ticks_ = ticks;
    ++edges_seen_;
  }
  // An edge before the turn was declared a stop: the turn was what the bank predicted.
  if (turned_ && !stop_declared_) turn_belief_ += (1.0 - turn_belief_) * kTurnBeliefGain;
  turned_ = false;
  aligned_ = false;
  stop_declared_ = false;
  last_event_ticks_ = ticks;
  have_edge_ = true;
  contradicted_ = false;
  if (learn && calibration_ != nullptr) {
    history_.push({ticks, edge});
    calibration_->learn(history_, axis_.clock_hz);
  }
}

bool EdgeKalmanEstimator::held_as_stop(double velocity, double since_edge_s) noexcept {
  // A turn is the predicted velocity going through zero after it had the newest edge's
  // direction (right after an edge that reverses, the bank may still go the old way: that
  // is lag, not a prediction).
  const double heading = velocity * direction_;
  if (heading > 0.0) aligned_ = true;
  if (!turned_ && aligned_ && heading < 0.0) {
    turned_ = true;
    turn_after_s_ = since_edge_s;
  }
  // A reversal brings the axis back over the edge about twice as long after it as the turn
  // (a parabola); measured on both suites, reversals took 1.1-2x, the bank's turn came early
  // on a dither up to 6x, and stops 6-95x (docs/estimators.md). No edge by kStopAfterTurn x:
  // this turn was a stop.
  if (turned_ && !stop_declared_ && since_edge_s > kStopAfterTurn * turn_after_s_) {
    stop_declared_ = true;
    turn_belief_ -= turn_belief_ * kTurnBeliefGain;
  }
  return turned_ && turn_belief_ < 0.5;
}

void EdgeKalmanEstimator::estimate_at(const Sample& sample, Estimate& out,
                                      std::uint32_t& status) noexcept {
  const std::int64_t c = sample.sample_count;
  if (!have_edge_) {
    // No edge seen yet: the middle of the interval the counter allows.
    out.position = static_cast<double>(c) + 0.5;
    return;
  }
  // A counter reading c: the axis is between edges c and c + 1 (their learned positions).
  const double low = edge_position(c);
  const double high = edge_position(wrapping_add(c, 1));
  double dt =
      static_cast<double>(wrapping_sub(sample.sample_ticks, filter_ticks_)) / axis_.clock_hz;
  const double r_bound = std::min(edge_variance(c), edge_variance(wrapping_add(c, 1)));
  const double slack = kBoundSlackSd * std::sqrt(r_bound);
  std::array<JerkModel, JerkFilterBank::kMaxModels> at = bank_.models();
  for (std::size_t i = 0; i < bank_.size(); ++i) predict(at[i], bank_.q(i), dt);
  const double since_edge_s =
      static_cast<double>(wrapping_sub(sample.sample_ticks, last_event_ticks_)) / axis_.clock_hz;
  if (held_as_stop(bank_.combined(at)[1], since_edge_s) && dt < config_.max_gap_s) {
    // The bank at rest where it is now: no velocity, no acceleration, until the next edge.
    bank_.advance(dt, !interacted_);
    interacted_ = true;
    bank_.limit(0.0, 0.0);
    filter_ticks_ = sample.sample_ticks;
    dt = 0.0;
    at = bank_.models();
  }
  bool binds = false;
  for (std::size_t i = 0; i < bank_.size(); ++i) {
    binds = binds ||
            JerkFilterBank::near_bounds(at[i], low - slack, high + slack, r_bound, kBindingSigmas);
  }
  const double predicted = bank_.combined(at)[0];
  // Contradicted: the prediction left the interval by more than an edge may be off. Then the
  // axis has slowed or stopped, until the next edge (as time_stamping does).
  if (!contradicted_ && (predicted < low - slack || predicted > high + slack)) {
    contradicted_ = true;
    contradicted_acceleration_ = std::fabs(bank_.combined(at)[2]);
  }
  std::array<double, 3> x{};
  if (binds && dt < config_.max_gap_s) {
    // The counter says where the axis is not: no edge came where the prediction had one due,
    // so the axis slowed or turned. That is a measurement, and the bank keeps it (it moves to
    // the sample instant; the next edge is later, and two predictions compose exactly).
    bank_.advance(dt, !interacted_);
    bank_.constrain(low - slack, high + slack, r_bound);
    filter_ticks_ = sample.sample_ticks;
    x = bank_.combined();
  } else {
    x = bank_.combined(at);
  }
  out.position = static_cast<double>(base_edge_) + x[0];
  out.velocity = x[1];
  out.acceleration = x[2];
  const double lo = static_cast<double>(base_edge_) + low;
  const double hi = static_cast<double>(base_edge_) + high;
  if (out.position < lo || out.position > hi) {
    out.position = std::clamp(out.position, lo, hi);
    status |= status::kClamped;
  }
  if (contradicted_) {
    const double since_edge =
        static_cast<double>(wrapping_sub(sample.sample_ticks, last_event_ticks_)) / axis_.clock_hz;
    // A reversal inside the interval is allowed: a parabola that leaves an edge and comes back
    // to it within dt peaks at a dt^2 / 8 <= w, so returns with |v| = a dt / 2 <= 4 w / dt:
    // the monotonic bound w / dt, 4 times wider. With w / dt itself, sines lost 2-4x at
    // every turnaround.
    // A reversal inside the interval at the acceleration a the bank had when contradicted
    // brings the axis back to the edge within sqrt(8 w / a); no edge long after that, and it
    // stopped instead: the monotonic bound w / dt holds.
    const double reversal_s = contradicted_acceleration_ > 0.0
                                  ? std::sqrt(8.0 * (high - low) / contradicted_acceleration_)
                                  : std::numeric_limits<double>::infinity();
    const double w =
        (since_edge > kStopAfterReversals * reversal_s ? 1.0 : kReversalWidths) * (high - low);
    std::uint32_t bound = 0;
    bound_to_standstill(since_edge, w, out, bound);
    if (bound != 0 && since_edge > 0.0) {
      // The bank too: a model that keeps a velocity the interval rules out drifts against
      // the bound through a whole dwell (+-10 counts/s swinging on an ideal trapezoid's
      // 0.5 s dwell) and reports it as soon as the bound lets go.
      bank_.limit(kStandstillVelocityCounts * w / since_edge,
                  kStandstillAccelerationCounts * w / (since_edge * since_edge));
    }
    status |= bound;
  }
}

std::string EdgeKalmanEstimator::learned_state() const {
  if (calibration_ == nullptr || !calibration_->learned_since_restore()) return {};
  return calibration_->to_text();
}

std::string EdgeKalmanEstimator::restore_state(const std::string& state) {
  if (calibration_ == nullptr) {
    return state.empty() ? std::string{}
                         : "edge_kalman without 'calibrate' = true keeps no learned state";
  }
  return calibration_->from_text(state);
}

}  // namespace edgestamp
