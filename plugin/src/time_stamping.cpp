#include "time_stamping.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <type_traits>

#include "estimate_guard.hpp"
#include "polynomial_fit.hpp"

namespace edgestamp {

TimeStampingEstimator::TimeStampingEstimator(const Axis& axis, const TimeStampingConfig& config)
    : axis_(axis), config_(config) {
  slide_ = config_.power_sums && config_.events >= kSlideMinEvents && !config_.calibrate &&
           !config_.auto_skip;
  window_.configure(config_.events, config_.skip, slide_);
  sums_.configure(config_.order);
  stride_ = config_.skip + 1;
  std::size_t history_events = 0;
  if (config_.auto_skip) {
    // Room for K at the largest stride, (n-1)(max_skip+1) + 1 events, and for the window in
    // which the edge-error pattern is measured.
    history_events = std::max<std::size_t>(
        std::size_t{config_.events - 1} * (config_.auto_skip_config.max_skip + 1) + 1,
        EdgeErrorPattern::kWindowEvents);
    auto_skip_ = AutoSkip(config_.events, config_.order, config_.auto_skip_config);
    stride_ = 1;
  }
  if (config_.calibrate) {
    calibration_ = std::make_unique<EdgeCalibration>(config_.calibration);
    history_events = std::max<std::size_t>(history_events, config_.calibration.window_events);
  }
  if (history_events > 0) history_.configure(history_events);
}

void TimeStampingEstimator::reset() noexcept {
  window_.reset();
  history_.reset();  // the edge table is the encoder's, not the motion's: it is kept
  auto_skip_.reset();
  if (config_.auto_skip) stride_ = 1;
  fit_ = FitCache{};
  sums_follow_window_ = false;
  started_ = false;
  have_event_ = false;
  contradicted_ = false;
  last_estimate_ = Estimate{};
}

Estimate TimeStampingEstimator::update(const Sample& sample) noexcept {
  std::uint32_t status = 0;
  Estimate out{};
  out.skip = config_.skip;
  if (calibration_ != nullptr) calibration_->begin_update();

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

  if ((sample.flags & EDGESTAMP_SAMPLE_REGISTER_FILE) != 0) {
    out.skip = sample.card_skip;
    const RegisterFileView k_set = take_register_file(sample, event_count, out, status);
    estimate_from(k_set, sample.sample_ticks, out, status);
  } else {
    take_event_stream(sample, event_count, out, status);
    if (config_.auto_skip) {
      out.skip = select_auto_skip();
      estimate_from(auto_k_, sample.sample_ticks, out, status);
    } else {
      estimate_from(window_, sample.sample_ticks, out, status);
    }
  }
  bound_to_count_interval(sample.sample_ticks, sample.sample_count, out, status);

  out.position *= axis_.rad_per_count;
  out.velocity *= axis_.rad_per_count;
  out.acceleration *= axis_.rad_per_count;
  last_sample_ticks_ = sample.sample_ticks;
  return finish_estimate(out, status, last_estimate_);
}

inline void TimeStampingEstimator::take_event_stream(const Sample& sample,
                                                     std::uint32_t event_count, Estimate& out,
                                                     std::uint32_t& status) {
  const bool lost = sample.overflow_count > 0;
  if (lost) {
    window_.count_lost(sample.overflow_count);
    if (history_.capacity() > 0) history_.push_lost(sample.overflow_count);
    status |= status::kEventsLost;
  }
  for (std::uint32_t i = 0; i < event_count; ++i) {
    const Event& event = sample.events[i];
    if (event.ticks > sample.sample_ticks || !accept_event(event, lost && i == 0, status)) {
      ++out.events_rejected;
    }
  }
  if (out.events_rejected > 0) status |= status::kBadInput;
  if (sample.sample_count != last_count_) {
    // Events are missing that the card did not report as lost.
    if (!lost) status |= status::kBadInput;
    last_count_ = sample.sample_count;
  }
}

TimeStampingEstimator::RegisterFileView TimeStampingEstimator::take_register_file(
    const Sample& sample, std::uint32_t event_count, Estimate& out, std::uint32_t& status) {
  // The card selected K itself; use its newest n registers, newest first, as long as
  // their times run backwards from the sample instant.
  RegisterFileView view{event_count > 0 ? sample.events + (event_count - 1) : nullptr, 0};
  std::int64_t previous_ticks = sample.sample_ticks;
  while (view.count < event_count && view.count < config_.events) {
    const Event& event = view.newest[-static_cast<std::ptrdiff_t>(view.count)];
    if (event.ticks > previous_ticks) break;
    previous_ticks = event.ticks;
    ++view.count;
  }
  if (view.count < event_count && view.count < config_.events) {
    out.events_rejected += event_count - view.count;
    status |= status::kBadInput;
  }
  if (sample.overflow_count > 0) status |= status::kEventsLost;
  if (view.count > 0) {
    last_event_ticks_ = view.newest->ticks;
    have_event_ = true;
  }
  last_count_ = sample.sample_count;
  return view;
}

bool TimeStampingEstimator::accept_event(const Event& event, bool after_lost_events,
                                         std::uint32_t& status) {
  if (have_event_ && event.ticks < last_event_ticks_) return false;  // time went backwards
  const std::int64_t step = wrapping_sub(event.count, last_count_);
  if (step == 0) return false;  // no transition: a duplicate
  if ((step > 1 || step < -1) && !after_lost_events) status |= status::kBadInput;

  // The position of an event is the edge it crossed: c-1 -> c and c -> c-1 both cross
  // edge c. Using the count after the transition instead would put a one-count step into
  // the window at every direction reversal.
  const std::int64_t edge = step > 0 ? event.count : wrapping_add(event.count, 1);
  window_.push({event.ticks, edge});
  if (history_.capacity() > 0) {
    history_.push({event.ticks, edge});
    if (calibration_ != nullptr) calibration_->learn(history_, axis_.clock_hz);
    if (config_.auto_skip) auto_skip_.count_event();
  }
  last_count_ = event.count;
  last_event_ticks_ = event.ticks;
  have_event_ = true;
  return true;
}

std::uint32_t TimeStampingEstimator::select_auto_skip() {
  const std::uint32_t skip = auto_skip_.update(history_, axis_.clock_hz, calibration_.get());
  stride_ = skip + 1;
  auto_k_.select(history_, stride_, config_.events);
  return skip;
}

template <typename EventSet>
void TimeStampingEstimator::estimate_from(const EventSet& k_set, std::int64_t sample_ticks,
                                          Estimate& out, std::uint32_t& status) {
  const std::uint32_t available = k_set.size();
  out.events_used = available;
  if (available < config_.events) status |= status::kWarmingUp;
  if (available == 0) {
    // No edge seen yet: the middle of the interval the counter allows.
    out.position = static_cast<double>(last_count_) + 0.5;
    return;
  }

  // The polynomial changes only when K does (a new event): between events, the samples
  // evaluate the same fit at a later instant, which costs a few multiplications.
  const EdgeEvent newest = k_set[0];
  if (!fit_.valid || fit_.newest.ticks != newest.ticks || fit_.newest.edge != newest.edge ||
      fit_.size != available || fit_.stride != stride_) {
    refit(k_set, available);
  }
  const std::uint32_t order = fit_.exact ? fit_.reference.order : fit_.polynomial.order;
  if (order < config_.order) status |= status::kWarmingUp;
  if (fit_.calibrated) status |= status::kCalibrated;
  PolynomialAtZero at{0.0, 0.0, 0.0};  // order 0: hold the newest edge
  const auto dt_ticks = static_cast<double>(wrapping_sub(sample_ticks, newest.ticks));
  if (fit_.exact) {
    at = evaluate(fit_.reference, dt_ticks / axis_.clock_hz);
  } else if (order >= 1) {
    at = fit_.polynomial.at(dt_ticks);
  }
  if (calibration_ != nullptr) {
    out.position = (static_cast<double>(newest.edge) + offset_counts(newest.edge)) + at.position;
  } else {
    out.position = static_cast<double>(newest.edge) + at.position;
  }
  out.velocity = at.velocity;
  out.acceleration = order >= 2 ? at.acceleration : 0.0;
}

template <typename EventSet>
void TimeStampingEstimator::refit(const EventSet& k_set, std::uint32_t available) {
  // Times in ticks and positions in counts relative to the newest event keep the numbers
  // small; the fit then does not depend on the sample instant (the paper's t := t - t_c is
  // the same polynomial, shifted), and the centred, scaled frame of the power sums keeps it
  // well conditioned (sliding_fit.hpp). A window too poorly conditioned for them is fitted
  // as before issue 18, by polynomial_fit.hpp.
  const EdgeEvent newest = k_set[0];
  const EdgeEvent oldest = k_set[available - 1];
  fit_.calibrated = calibration_ != nullptr;  // every event of K has a calibrated edge
  for (std::uint32_t i = 0; fit_.calibrated && i < available; ++i) {
    fit_.calibrated = calibration_->calibrated(k_set[i].edge);
  }
  fit_.exact = false;
  std::uint32_t order = std::min(config_.order, available - 1);
  if (!fits_by_sums(k_set)) {
    sums_follow_window_ = false;
    while (order >= 1 && !fit_reference(k_set, available, order)) {
      --order;  // too few distinct time stamps for this order
    }
    fit_.exact = order >= 1;
  }
  bool have_sums = order >= 1 && fits_by_sums(k_set) && take_sums(k_set, available);
  while (order >= 1 && fits_by_sums(k_set)) {
    const SlidingFit::Solved solved =
        have_sums ? sums_.solve(order, newest, oldest, axis_.clock_hz, fit_.polynomial)
                  : SlidingFit::Solved::kUseReference;
    if (solved == SlidingFit::Solved::kYes) break;
    if (solved == SlidingFit::Solved::kDrifted) {
      have_sums = accumulate_sums(k_set, available);  // in K's own frame again
      continue;
    }
    if (fit_reference(k_set, available, order)) {
      fit_.exact = true;
      break;
    }
    --order;  // too few distinct time stamps for this order
  }
  if (order == 0) fit_.polynomial = TickPolynomial{};
  fit_.valid = true;
  fit_.newest = newest;
  fit_.size = available;
  fit_.stride = stride_;
}

template <typename EventSet>
bool TimeStampingEstimator::fit_reference(const EventSet& k_set, std::uint32_t available,
                                          std::uint32_t order) {
  const EdgeEvent newest = k_set[0];
  std::array<double, kMaxFitEvents> tau_s;  // only [0, available) is written and read
  std::array<double, kMaxFitEvents> x_counts;
  for (std::uint32_t i = 0; i < available; ++i) {
    tau_s[i] = static_cast<double>(wrapping_sub(k_set[i].ticks, newest.ticks)) / axis_.clock_hz;
    x_counts[i] = static_cast<double>(wrapping_sub(k_set[i].edge, newest.edge));
  }
  if (calibration_ != nullptr) {
    // Corrected positions: where each edge really is (the learned table), not where it
    // should be.
    const double newest_offset = offset_counts(newest.edge);
    for (std::uint32_t i = 0; i < available; ++i) {
      x_counts[i] += offset_counts(k_set[i].edge) - newest_offset;
    }
  }
  return fit_polynomial(order, tau_s.data(), x_counts.data(), available, fit_.reference);
}

template <typename EventSet>
bool TimeStampingEstimator::fits_by_sums(const EventSet& /*k_set*/) const {
  // A card's register file holds the K that window_ would select (skip on the card): fitted
  // the same way, the two give the same bits (Compare.HardwareSkipEqualsSoftwareSkipBitForBit).
  if constexpr (std::is_same_v<EventSet, FitWindow>) {
    return slide_ || (config_.power_sums && calibration_ == nullptr);
  } else if constexpr (std::is_same_v<EventSet, RegisterFileView>) {
    return config_.power_sums && calibration_ == nullptr;
  }
  return false;
}

template <typename EventSet>
bool TimeStampingEstimator::take_sums(const EventSet& k_set, std::uint32_t available) {
  if constexpr (std::is_same_v<EventSet, FitWindow>) {
    if (slide_) {
      // Slide along the journal when the sums held K at its last clear.
      const bool slid = sums_follow_window_ && sums_.follow(window_, available);
      sums_follow_window_ = true;
      if (slid) return true;
      return accumulate_sums(k_set, available);
    }
  }
  sums_follow_window_ = false;
  return accumulate_sums(k_set, available);
}

template <typename EventSet>
bool TimeStampingEstimator::accumulate_sums(const EventSet& k_set, std::uint32_t available) {
  if (calibration_ == nullptr || available == 0) return sums_.rebuild(k_set, available);
  // Corrected positions: where each edge really is (the learned table), not where it should
  // be. Never slid: learning moves the table under the events of K.
  const EdgeEvent newest = k_set[0];
  const double newest_offset = offset_counts(newest.edge);
  std::array<double, kMaxFitEvents> dt_ticks;  // only [0, available) is written and read
  std::array<double, kMaxFitEvents> x_counts;
  for (std::uint32_t i = 0; i < available; ++i) {
    const EdgeEvent event = k_set[i];
    dt_ticks[i] = static_cast<double>(wrapping_sub(event.ticks, newest.ticks));
    x_counts[i] = static_cast<double>(wrapping_sub(event.edge, newest.edge)) +
                  (offset_counts(event.edge) - newest_offset);
  }
  return sums_.rebuild(dt_ticks.data(), x_counts.data(), available, newest.ticks, newest.edge);
}

inline void TimeStampingEstimator::bound_to_count_interval(std::int64_t sample_ticks,
                                                           std::int64_t sample_count, Estimate& out,
                                                           std::uint32_t& status) {
  // A counter reading c means the axis is in [c, c + 1) counts: with calibration, between
  // the true positions of edges c and c + 1. An extrapolation outside it is known to be
  // wrong, so the nearest point of the interval replaces it.
  double low = static_cast<double>(sample_count);
  double high = low + 1.0;
  double tolerance = kUncalibratedEdgeToleranceCounts;
  if (calibration_ != nullptr) {
    low += offset_counts(sample_count);
    high += offset_counts(wrapping_add(sample_count, 1));
    tolerance = interval_tolerance_counts(sample_count);
  }
  const bool contradicted = out.position < low - tolerance || out.position > high + tolerance;
  if (out.position < low || out.position > high) {
    out.position = std::clamp(out.position, low, high);
    status |= status::kClamped;
  }
  // The velocity is bounded only once the fit's extrapolation has left the interval, by more
  // than where its edges may lie, since the newest edge: until then the fit agrees with the
  // counter, and it is the better estimate. A fit through accelerating or reversing motion
  // rightly reports more than the interval's width over the time since the edge (that is
  // only the mean speed since, for motion in one direction), and bounding it always cost 2
  // to 10 times the fit's own error on smooth motion (docs/time_stamping.md, "Standstill").
  // Once contradicted, the axis has slowed or stopped: bounded until the next edge.
  if (!have_event_) return;
  if (contradicted) {
    contradicted_ = true;
    contradicted_event_ticks_ = last_event_ticks_;
  }
  if (!contradicted_ || contradicted_event_ticks_ != last_event_ticks_) return;
  const double dt_s =
      static_cast<double>(wrapping_sub(sample_ticks, last_event_ticks_)) / axis_.clock_hz;
  bound_to_standstill(dt_s, high - low, out, status);
}

double TimeStampingEstimator::interval_tolerance_counts(std::int64_t sample_count) const {
  const bool learned = calibration_ != nullptr && calibration_->learned(sample_count) &&
                       calibration_->learned(wrapping_add(sample_count, 1));
  return learned ? kCalibratedEdgeToleranceCounts : kUncalibratedEdgeToleranceCounts;
}

std::string TimeStampingEstimator::learned_state() const {
  if (calibration_ == nullptr || !calibration_->learned_since_restore()) return {};
  return calibration_->to_text();
}

std::string TimeStampingEstimator::restore_state(const std::string& state) {
  if (calibration_ == nullptr) {
    return state.empty() ? std::string{}
                         : "time stamping without 'calibrate' = true keeps no learned state";
  }
  return calibration_->from_text(state);
}

}  // namespace edgestamp
