#include "axis_pipeline.hpp"

#include <cmath>
#include <cstring>
#include <numbers>

#include "edgestamp/runtime/error.hpp"
#include "edgestamp/runtime/host_status.hpp"

namespace edgestamp {

namespace {

bool valid_width(unsigned bits) { return bits == 16 || bits == 32 || bits == 64; }

bool positive(double value) { return std::isfinite(value) && value > 0.0; }

// What the wire may carry but the decoder must never see.
// Positive is not enough: a denormal rate or a tiny resolution makes seq / rate, or a
// position of any 64-bit count, infinite, so every derived scale must be finite too.
bool batch_is_valid(const msg::EncoderEventBatch& b) {
  return b.event_count() <= b.events().size() && valid_width(b.counter_bits()) &&
         valid_width(b.timestamp_bits()) && positive(b.clock_hz()) && positive(b.rate_hz()) &&
         b.rate_hz() <= b.clock_hz() && positive(b.counts_per_rev()) &&
         std::isfinite(b.initial_position_rad()) && std::isfinite(b.clock_hz() / b.rate_hz()) &&
         std::isfinite(static_cast<double>(b.sequence_number()) / b.rate_hz()) &&
         std::isfinite(2.0 * std::numbers::pi / b.counts_per_rev() * 0x1p64);  // any count
}

void fill(const msg::EncoderEventBatch& batch, double rate_hz, const std::string& name,
          const Estimate& e, std::uint32_t status, msg::Estimate& out) {
  out.axis(batch.axis());
  std::array<char, 32> label{};
  std::strncpy(label.data(), name.c_str(), label.size() - 1);
  out.estimator(label);
  out.source_sequence_number(batch.sequence_number());
  out.sample_time_s(static_cast<double>(batch.sequence_number()) / rate_hz);
  out.position(e.position);
  out.velocity(e.velocity);
  out.acceleration(e.acceleration);
  out.status(status);
  out.events_used(e.events_used);
  out.skip(e.skip);
  out.events_rejected(e.events_rejected);
  out.source_publish_time_ns(batch.publish_time_ns());
}

}  // namespace

AxisPipeline::AxisPipeline(std::uint32_t axis, const std::vector<EstimatorEntry>& estimators,
                           const PluginLibrary& plugin)
    : axis_(axis), specs_(estimators), plugin_(plugin), last_(estimators.size()), events_(64) {}

bool AxisPipeline::same_card(const msg::EncoderEventBatch& b) const {
  return b.clock_hz() == clock_hz_ && b.rate_hz() == rate_hz_ &&
         b.counts_per_rev() == counts_per_rev_ && b.counter_bits() == counter_bits_ &&
         b.timestamp_bits() == timestamp_bits_;
}

bool AxisPipeline::restart(const msg::EncoderEventBatch& b, const PluginLibrary* plugin) {
  clock_hz_ = b.clock_hz();
  rate_hz_ = b.rate_hz();
  counts_per_rev_ = b.counts_per_rev();
  counter_bits_ = b.counter_bits();
  timestamp_bits_ = b.timestamp_bits();
  rad_per_count_ = 2.0 * std::numbers::pi / counts_per_rev_;
  decoder_ = std::make_unique<RegisterDecoder>(RegisterWidths{counter_bits_, timestamp_bits_});
  if (plugin != nullptr) {
    // A new clock or resolution means new estimator instances (their Axis is fixed).
    // The plugin may refuse an axis the batch checks let through (its own parameter limits
    // against this clock or resolution): never an exception out of the listener thread.
    estimators_.clear();
    const Axis axis{clock_hz_, rad_per_count_};
    try {
      for (const EstimatorEntry& e : specs_) {
        estimators_.push_back(
            plugin->create(e.spec.name, e.spec.strategy, axis, e.spec.parameters));
      }
    } catch (const Error&) {
      estimators_.clear();
      return false;
    }
  } else {
    for (auto& estimator : estimators_) estimator->reset();
  }
  return true;
}

void AxisPipeline::hold(const msg::EncoderEventBatch& batch, std::uint32_t status,
                        std::vector<msg::Estimate>& out) {
  // An invalid batch may not even carry a usable rate for its sample time.
  const double own = static_cast<double>(batch.sequence_number()) / batch.rate_hz();
  const double rate_hz = positive(batch.rate_hz()) && std::isfinite(own) ? batch.rate_hz()
                         : rate_hz_ > 0.0                                ? rate_hz_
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

std::size_t AxisPipeline::process(const msg::EncoderEventBatch& batch, HostStats& stats,
                                  std::vector<msg::Estimate>& out) {
  const std::size_t n = check_and_estimate(batch, stats, out);
  if (n > 0) {
    stale_ = false;
    last_out_.assign(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(n));
  }
  return n;
}

std::size_t AxisPipeline::check_and_estimate(const msg::EncoderEventBatch& batch, HostStats& stats,
                                             std::vector<msg::Estimate>& out) {
  ++stats.batches;
  out.resize(specs_.size());
  // A card that restarts counts from 0 again: a new run of the axis, not a stale batch.
  const bool card_restarted = started_ && batch.sequence_number() == 0 && last_sequence_ > 0;
  if (started_ && !card_restarted && batch.sequence_number() <= last_sequence_) {
    ++(batch.sequence_number() == last_sequence_ ? stats.duplicates : stats.out_of_order);
    return 0;
  }
  if (!batch_is_valid(batch) || batch.axis() != axis_) {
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
  if (!started_ || estimators_.empty() || !same_card(batch)) {
    reset = started_;
    if (!restart(batch, &plugin_)) {
      // Refused like an invalid batch; with no estimators the next batch tries again.
      ++stats.invalid_batches;
      if (started_) ++refused_since_valid_;
      hold(batch, status::kBadInput | status::kInvalidBatch, out);
      return specs_.size();
    }
  } else if (card_restarted) {
    reset = true;
    restart(batch, nullptr);
  } else {
    if (batch.sequence_number() > last_sequence_ + 1) {
      const std::uint64_t gap = batch.sequence_number() - last_sequence_ - 1;
      stats.missing_batches += gap - std::min(gap, refused_since_valid_);
      host_status |= status::kSequenceGap;
      reset = true;  // the events in between are gone: the fit windows are broken
    }
    // Time must advance by about one period per batch; anything else (a tick going back,
    // a wrap missed) would decode into a wild jump.
    const std::uint64_t mask = register_mask(timestamp_bits_);
    const std::uint64_t step = (batch.sample_ticks() - last_ticks_raw_) & mask;
    const double expected =
        clock_hz_ / rate_hz_ * static_cast<double>(batch.sequence_number() - last_sequence_);
    if (step == 0 || static_cast<double>(step) > 4.0 * expected) {
      host_status |= status::kBadInput;
      reset = true;
    }
    if (reset) restart(batch, nullptr);
  }
  if (reset) {
    ++stats.axis_resets;
    host_status |= status::kAxisReset;
  }

  const std::uint32_t count = batch.event_count();
  RawEvent raw[64];
  for (std::uint32_t i = 0; i < count; ++i) {
    raw[i] = {batch.events()[i].ticks(), batch.events()[i].count()};
  }
  Sample sample = decoder_->decode(batch.sample_ticks(), batch.sample_count(), raw, count,
                                   events_.data(), events_.size(), batch.overflow_count());
  sample.flags = batch.flags();
  sample.card_skip = batch.card_skip();

  if (!started_ || card_restarted) {
    // Sequence 0: the card says where its count is (initial_position_rad).
    position_offset_rad_ =
        batch.initial_position_rad() - static_cast<double>(sample.sample_count) * rad_per_count_;
  } else if (reset) {
    // The decoder starts a new origin; carry the position over by the counter's own step.
    const std::int64_t moved = sign_extend(batch.sample_count() - last_count_raw_, counter_bits_);
    // In double: exact below 2^53 counts, and no int64 overflow on a corrupt batch (found
    // by fuzz_event_batch_cdr).
    position_offset_rad_ += (static_cast<double>(last_count_) + static_cast<double>(moved) -
                             static_cast<double>(sample.sample_count)) *
                            rad_per_count_;
  }
  started_ = true;
  refused_since_valid_ = 0;
  last_sequence_ = batch.sequence_number();
  last_ticks_raw_ = batch.sample_ticks();
  last_count_raw_ = batch.sample_count();
  last_count_ = sample.sample_count;

  for (std::size_t i = 0; i < estimators_.size(); ++i) {
    Estimate e = estimators_[i]->update(sample);
    e.position += position_offset_rad_;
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
  return estimators_.size();
}

}  // namespace edgestamp
