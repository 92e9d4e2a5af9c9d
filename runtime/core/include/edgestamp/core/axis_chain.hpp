// One axis's chain from a card's raw registers to its estimates: register decoding, every
// estimator of the axis, and the position offset that puts the estimates in the card's frame.
// The one implementation used by `compare`, the DDS estimator host and embedding
// applications (examples/embed), so all three give the same numbers for the same registers.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "edgestamp/core/counter_card.hpp"
#include "edgestamp/core/register_decoder.hpp"
#include "edgestamp/estimator.hpp"

namespace edgestamp {

// The registers of one controller sample as a card latched them: a view, owning nothing.
struct RawSample {
  std::uint64_t sample_ticks_raw = 0;
  std::uint64_t sample_count_raw = 0;
  const RawEvent* events = nullptr;  // oldest first
  std::size_t event_count = 0;
  std::uint32_t overflow_count = 0;  // events the card dropped
  std::uint32_t sample_flags = 0;    // EDGESTAMP_SAMPLE_*
  std::uint32_t card_skip = 0;
};

// A batch's registers as a RawSample (the view refers to batch.events).
RawSample raw_sample(const RawBatch& batch) noexcept;

// What an estimator instance of this card's axis is told: its clock and the size of a count
// (a rotary axis: 2 pi / counts_per_rev rad).
Axis estimator_axis(const CardProperties& card) noexcept;

class AxisChain {
 public:
  // `estimators` were created for estimator_axis(card). Holds up to `max_events` decoded
  // events per sample (more are counted as overflow); reserve_events() makes room for more.
  AxisChain(const CardProperties& card, std::vector<std::unique_ptr<Estimator>> estimators,
            std::size_t max_events = kMaxFitEvents);

  const CardProperties& card() const noexcept { return card_; }
  std::size_t size() const noexcept { return estimators_.size(); }
  Estimator& estimator(std::size_t i) noexcept { return *estimators_[i]; }
  const Estimator& estimator(std::size_t i) const noexcept { return *estimators_[i]; }

  // Not real-time (it may allocate): room for `count` events per sample.
  void reserve_events(std::size_t count);

  // One controller sample: decodes `raw` and writes estimator i's estimate, its position in
  // the card's frame, to out[i] (out.size() >= size()). Returns the decoded sample (its events
  // stay valid until the next call). Real-time: no allocation, no locks, no exceptions.
  const Sample& update(const RawSample& raw, std::span<Estimate> out) noexcept;

  // The next update starts a new run of the card: decoder and estimators forget their
  // history, and that sample's count is at `initial_position_rad` (as at construction, where
  // it is card().initial_position_rad). Real-time.
  void start(double initial_position_rad) noexcept;

  // Continuity was lost (samples missing, time jumped): decoder and estimators restart, and
  // the position carries over by the counter register's own step since the last sample.
  // Real-time.
  void resume() noexcept;

  // Like resume(), but this chain was just built for a card that replaced `previous` mid-run:
  // the position carries over from previous's last sample.
  void carry_over_from(const AxisChain& previous) noexcept;

 private:
  enum class Origin { kCard, kCarryOver, kContinue };

  CardProperties card_;
  double rad_per_count_;
  std::vector<std::unique_ptr<Estimator>> estimators_;
  RegisterDecoder decoder_;
  std::vector<Event> events_;
  Sample sample_{};
  Origin origin_ = Origin::kCard;
  double initial_position_rad_;
  double position_offset_rad_ = 0.0;
  bool has_last_ = false;
  std::uint64_t last_count_raw_ = 0;
  std::int64_t last_count_ = 0;
};

}  // namespace edgestamp
