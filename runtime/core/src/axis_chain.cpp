#include "edgestamp/core/axis_chain.hpp"

#include <numbers>

namespace edgestamp {

RawSample raw_sample(const RawBatch& batch) noexcept {
  return {batch.sample_ticks_raw, batch.sample_count_raw, batch.events.data(), batch.events.size(),
          batch.overflow_count,   batch.sample_flags,     batch.card_skip};
}

Axis estimator_axis(const CardProperties& card) noexcept {
  return {card.clock_hz, 2.0 * std::numbers::pi / card.counts_per_rev};
}

AxisChain::AxisChain(const CardProperties& card, std::vector<std::unique_ptr<Estimator>> estimators,
                     std::size_t max_events)
    : card_(card),
      rad_per_count_(estimator_axis(card).rad_per_count),
      estimators_(std::move(estimators)),
      decoder_(card.widths),
      events_(max_events),
      initial_position_rad_(card.initial_position_rad) {}

void AxisChain::reserve_events(std::size_t count) {
  if (events_.size() < count) events_.resize(count);
}

void AxisChain::start(double initial_position_rad) noexcept {
  decoder_.reset();
  for (auto& estimator : estimators_) estimator->reset();
  origin_ = Origin::kCard;
  initial_position_rad_ = initial_position_rad;
}

void AxisChain::resume() noexcept {
  decoder_.reset();
  for (auto& estimator : estimators_) estimator->reset();
  origin_ = has_last_ ? Origin::kCarryOver : Origin::kCard;
}

void AxisChain::carry_over_from(const AxisChain& previous) noexcept {
  if (!previous.has_last_) return;
  position_offset_rad_ = previous.position_offset_rad_;
  last_count_raw_ = previous.last_count_raw_;
  last_count_ = previous.last_count_;
  has_last_ = true;
  origin_ = Origin::kCarryOver;
}

const Sample& AxisChain::update(const RawSample& raw, std::span<Estimate> out) noexcept {
  sample_ = decoder_.decode(raw.sample_ticks_raw, raw.sample_count_raw, raw.events, raw.event_count,
                            events_.data(), events_.size(), raw.overflow_count);
  sample_.flags = raw.sample_flags;
  sample_.card_skip = raw.card_skip;
  if (origin_ == Origin::kCard) {
    // Decoded counts start wherever the registers did; the card says what position the first
    // sample's count is.
    position_offset_rad_ =
        initial_position_rad_ - static_cast<double>(sample_.sample_count) * rad_per_count_;
  } else if (origin_ == Origin::kCarryOver) {
    // The decoder starts a new origin; carry the position over by the counter's own step.
    // In double: exact below 2^53 counts, and no int64 overflow on corrupt registers (found
    // by fuzz_event_batch_cdr).
    const std::int64_t moved =
        sign_extend(raw.sample_count_raw - last_count_raw_, card_.widths.counter_bits);
    position_offset_rad_ += (static_cast<double>(last_count_) + static_cast<double>(moved) -
                             static_cast<double>(sample_.sample_count)) *
                            rad_per_count_;
  }
  origin_ = Origin::kContinue;
  has_last_ = true;
  last_count_raw_ = raw.sample_count_raw;
  last_count_ = sample_.sample_count;
  for (std::size_t i = 0; i < estimators_.size(); ++i) {
    Estimate e = estimators_[i]->update(sample_);
    e.position += position_offset_rad_;
    out[i] = e;
  }
  return sample_;
}

}  // namespace edgestamp
