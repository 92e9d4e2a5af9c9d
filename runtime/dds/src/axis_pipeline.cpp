#include "edgestamp/dds/axis_pipeline.hpp"

#include <cmath>
#include <cstring>
#include <numbers>

#include "edgestamp/core/error.hpp"
#include "edgestamp/core/host_status.hpp"

namespace edgestamp {

namespace {

bool valid_width(unsigned bits) { return bits == 16 || bits == 32 || bits == 64; }

bool positive(double value) { return std::isfinite(value) && value > 0.0; }

// What the wire may carry but the decoder must never see.
// Positive is not enough: a denormal rate or a tiny resolution makes seq / rate, or a
// position of any 64-bit count, infinite, so every derived scale must be finite too.
bool batch_is_valid(const WireBatch& b) {
  return b.event_count <= b.event_capacity && valid_width(b.counter_bits) &&
         valid_width(b.timestamp_bits) && positive(b.clock_hz) && positive(b.rate_hz) &&
         b.rate_hz <= b.clock_hz && positive(b.counts_per_rev) &&
         std::isfinite(b.initial_position_rad) && std::isfinite(b.clock_hz / b.rate_hz) &&
         std::isfinite(static_cast<double>(b.sequence_number) / b.rate_hz) &&
         std::isfinite(2.0 * std::numbers::pi / b.counts_per_rev * 0x1p64);  // any count
}

CardProperties card_of(const WireBatch& b) {
  CardProperties card;
  card.clock_hz = b.clock_hz;
  card.rate_hz = b.rate_hz;
  card.counts_per_rev = b.counts_per_rev;
  card.widths = {b.counter_bits, b.timestamp_bits};
  card.initial_position_rad = b.initial_position_rad;
  return card;
}

void fill(const WireBatch& batch, double rate_hz, const std::string& name, const Estimate& e,
          std::uint32_t status, msg::Estimate& out) {
  out.axis(batch.axis);
  std::array<char, 32> label{};
  std::strncpy(label.data(), name.c_str(), label.size() - 1);
  out.estimator(label);
  out.source_sequence_number(batch.sequence_number);
  out.sample_time_s(static_cast<double>(batch.sequence_number) / rate_hz);
  out.position(e.position);
  out.velocity(e.velocity);
  out.acceleration(e.acceleration);
  out.status(status);
  out.events_used(e.events_used);
  out.skip(e.skip);
  out.events_rejected(e.events_rejected);
  out.source_publish_time_ns(batch.publish_time_ns);
}

}  // namespace

AxisPipeline::AxisPipeline(std::uint32_t axis, const std::vector<EstimatorConfig>& estimators,
                           const PluginLibrary& plugin)
    : axis_(axis),
      specs_(estimators),
      plugin_(plugin),
      estimates_(estimators.size()),
      last_(estimators.size()) {}

bool AxisPipeline::same_card(const WireBatch& b) const {
  const CardProperties& card = chain_->card();
  return b.clock_hz == card.clock_hz && b.rate_hz == card.rate_hz &&
         b.counts_per_rev == card.counts_per_rev && b.counter_bits == card.widths.counter_bits &&
         b.timestamp_bits == card.widths.timestamp_bits;
}

bool AxisPipeline::rebuild(const WireBatch& b) {
  rate_hz_ = b.rate_hz;
  const CardProperties card = card_of(b);
  // A new clock or resolution means new estimator instances (their Axis is fixed).
  // The plugin may refuse an axis the batch checks let through (its own parameter limits
  // against this clock or resolution): never an exception out of the listener thread.
  std::vector<std::unique_ptr<Estimator>> estimators;
  try {
    for (const EstimatorConfig& e : specs_) {
      estimators.push_back(
          plugin_.create(e.spec.name, e.spec.strategy, estimator_axis(card), e.spec.parameters));
    }
  } catch (const Error&) {
    chain_ready_ = false;  // the old chain stays, for the position to carry over from
    return false;
  }
  auto chain = std::make_unique<AxisChain>(card, std::move(estimators));
  // A card that changed mid-run (not from sequence 0) keeps the axis's position.
  if (started_ && chain_) chain->carry_over_from(*chain_);
  chain_ = std::move(chain);
  chain_ready_ = true;
  return true;
}

void AxisPipeline::hold(const WireBatch& batch, std::uint32_t status,
                        std::vector<msg::Estimate>& out) {
  // An invalid batch may not even carry a usable rate for its sample time.
  const double own = static_cast<double>(batch.sequence_number) / batch.rate_hz;
  const double rate_hz = positive(batch.rate_hz) && std::isfinite(own) ? batch.rate_hz
                         : rate_hz_ > 0.0                              ? rate_hz_
                                                                       : 1.0;
  for (std::size_t i = 0; i < specs_.size(); ++i) {
    fill(batch, rate_hz, specs_[i].spec.name, last_[i], status, out[i]);
  }
}

std::size_t AxisPipeline::stale(std::vector<msg::Estimate>& out) {
  if (!started_ || stale_ || last_out_.size() != specs_.size()) return 0;
  stale_ = true;
  out = last_out_;
  for (msg::Estimate& e : out) e.status((e.status() & ~status::kValid) | status::kStale);
  return out.size();
}

std::size_t AxisPipeline::process(const WireBatch& batch, HostStats& stats,
                                  std::vector<msg::Estimate>& out) {
  const std::size_t n = check_and_estimate(batch, stats, out);
  if (n > 0) {
    stale_ = false;
    last_out_.assign(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(n));
  }
  return n;
}

std::size_t AxisPipeline::check_and_estimate(const WireBatch& batch, HostStats& stats,
                                             std::vector<msg::Estimate>& out) {
  ++stats.batches;
  out.resize(specs_.size());
  // A card that restarts counts from 0 again: a new run of the axis, not a stale batch.
  const bool card_restarted = started_ && batch.sequence_number == 0 && last_sequence_ > 0;
  if (started_ && !card_restarted && batch.sequence_number <= last_sequence_) {
    ++(batch.sequence_number == last_sequence_ ? stats.duplicates : stats.out_of_order);
    return 0;
  }
  if (!batch_is_valid(batch) || batch.axis != axis_) {
    // Its sequence number is not trusted either: a corrupt one must not rewind the axis or
    // silence it. The next valid batch shows the gap (and resets) without counting this one
    // as missing.
    ++stats.invalid_batches;
    if (started_) ++refused_since_valid_;
    hold(batch, status::kBadInput | status::kInvalidBatch, out);
    return specs_.size();
  }

  std::uint32_t host_status = 0;
  bool reset = false;
  if (!started_ || !chain_ready_ || !same_card(batch)) {
    reset = started_;
    if (!rebuild(batch)) {
      // Refused like an invalid batch; with no chain the next batch tries again.
      ++stats.invalid_batches;
      if (started_) ++refused_since_valid_;
      hold(batch, status::kBadInput | status::kInvalidBatch, out);
      return specs_.size();
    }
    if (card_restarted) chain_->start(batch.initial_position_rad);
  } else if (card_restarted) {
    reset = true;
    chain_->start(batch.initial_position_rad);
  } else {
    if (batch.sequence_number > last_sequence_ + 1) {
      const std::uint64_t gap = batch.sequence_number - last_sequence_ - 1;
      stats.missing_batches += gap - std::min(gap, refused_since_valid_);
      host_status |= status::kSequenceGap;
      reset = true;  // the events in between are gone: the fit windows are broken
    }
    // Time must advance by about one period per batch; anything else (a tick going back,
    // a wrap missed) would decode into a wild jump.
    const CardProperties& card = chain_->card();
    const std::uint64_t mask = register_mask(card.widths.timestamp_bits);
    const std::uint64_t step = (batch.sample_ticks - last_ticks_raw_) & mask;
    const double expected =
        card.clock_hz / card.rate_hz * static_cast<double>(batch.sequence_number - last_sequence_);
    if (step == 0 || static_cast<double>(step) > 4.0 * expected) {
      host_status |= status::kBadInput;
      reset = true;
    }
    if (reset) chain_->resume();
  }
  if (reset) {
    ++stats.axis_resets;
    host_status |= status::kAxisReset;
  }

  // The wire's events into the chain's raw registers: the one conversion at the DDS edge.
  for (std::size_t i = 0; i < batch.event_count; ++i) {
    raw_[i] = {batch.events[i].ticks(), batch.events[i].count()};
  }
  chain_->update({batch.sample_ticks, batch.sample_count, raw_, batch.event_count,
                  batch.overflow_count, batch.flags, batch.card_skip},
                 estimates_);
  started_ = true;
  refused_since_valid_ = 0;
  last_sequence_ = batch.sequence_number;
  last_ticks_raw_ = batch.sample_ticks;

  for (std::size_t i = 0; i < estimates_.size(); ++i) {
    const Estimate& e = estimates_[i];
    if (!(std::isfinite(e.position) && std::isfinite(e.velocity) &&
          std::isfinite(e.acceleration))) {
      // The last line of defence: whatever got past the checks, no inf or NaN goes out.
      fill(batch, rate_hz_, specs_[i].spec.name, last_[i],
           status::kBadInput | status::kInvalidBatch | host_status, out[i]);
      continue;
    }
    last_[i] = e;
    fill(batch, rate_hz_, specs_[i].spec.name, e, e.status | host_status, out[i]);
  }
  return estimates_.size();
}

}  // namespace edgestamp
