#include "edgestamp/dds/axis_pipeline.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>

#include "edgestamp/core/error.hpp"
#include "edgestamp/core/host_status.hpp"
#include "edgestamp/core/learned_state.hpp"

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

void fill(const WireBatch& batch, double rate_hz, const Estimate& e, std::uint32_t status,
          AxisResult& out) {
  out.axis = batch.axis;
  out.source_sequence_number = batch.sequence_number;
  out.sample_time_s = static_cast<double>(batch.sequence_number) / rate_hz;
  out.position = e.position;
  out.velocity = e.velocity;
  out.acceleration = e.acceleration;
  out.status = status;
  out.events_used = e.events_used;
  out.skip = e.skip;
  out.events_rejected = e.events_rejected;
  out.source_publish_time_ns = batch.publish_time_ns;
}

bool same_properties(const CardProperties& a, const CardProperties& b) {
  return a.clock_hz == b.clock_hz && a.rate_hz == b.rate_hz &&
         a.counts_per_rev == b.counts_per_rev && a.widths.counter_bits == b.widths.counter_bits &&
         a.widths.timestamp_bits == b.widths.timestamp_bits;
}

bool any_file(const std::vector<std::string>& files) {
  return std::any_of(files.begin(), files.end(), [](const std::string& f) { return !f.empty(); });
}

}  // namespace

AxisPipeline::AxisPipeline(std::uint32_t axis, std::vector<EstimatorConfig> estimators,
                           const PluginLibrary& plugin)
    : axis_(axis),
      specs_(std::move(estimators)),
      plugin_(plugin),
      estimates_(specs_.size()),
      last_(specs_.size()) {
  for (const EstimatorConfig& e : specs_) {
    state_files_.push_back(e.calibration_file);
    std::array<char, 32>& label = labels_.emplace_back();
    std::strncpy(label.data(), e.spec.name.c_str(), label.size() - 1);
  }
}

std::unique_ptr<AxisChain> AxisPipeline::build(const CardProperties& card) const {
  std::vector<std::unique_ptr<Estimator>> estimators;
  for (const EstimatorConfig& e : specs_) {
    try {
      estimators.push_back(plugin_of(e, plugin_)
                               .create_for_host(e.spec.name, e.spec.strategy, estimator_axis(card),
                                                e.spec.parameters, card.rate_hz));
    } catch (const Error& error) {
      throw Error(e.location + error.what());
    }
  }
  return std::make_unique<AxisChain>(card, std::move(estimators));
}

std::vector<LearnedStateFile> AxisPipeline::learned_state_files(const CardProperties& card,
                                                                const std::string& encoder) const {
  std::vector<LearnedStateFile> files;
  for (std::size_t i = 0; i < specs_.size(); ++i) {
    files.push_back({state_files_[i],
                     {std::to_string(axis_), specs_[i].spec.name, specs_[i].spec.strategy,
                      card.counts_per_rev, encoder}});
  }
  return files;
}

void AxisPipeline::prepare(const CardProperties& card, const std::string& encoder) {
  auto chain = build(card);
  load_learned_state(*chain, learned_state_files(card, encoder));
  configured_encoder_ = encoder;
  prepared_ = std::move(chain);
}

std::size_t AxisPipeline::save_learned_state() {
  // The chain that loaded the files is the one whose learning they keep: the current one, or
  // the one a card change replaced (kept for this).
  const AxisChain* owner = state_owner_       ? state_owner_.get()
                           : chain_has_state_ ? chain_.get()
                                              : nullptr;
  if (owner == nullptr) return 0;
  // After prepare() only its chain can hold the state (a batch's card then never loads it).
  const std::string encoder =
      !configured_encoder_.empty() ? configured_encoder_ : describe_card(owner->card());
  return edgestamp::save_learned_state(*owner, learned_state_files(owner->card(), encoder));
}

bool AxisPipeline::same_card(const WireBatch& b) const {
  return same_properties(chain_->card(), card_of(b));
}

AxisPipeline::Rebuilt AxisPipeline::rebuild(const WireBatch& b, HostStats& stats) {
  rate_hz_ = b.rate_hz;
  const CardProperties card = card_of(b);
  std::unique_ptr<AxisChain> chain;
  bool has_state = false;
  // An axis the configuration did not describe (or not with this card) may still have a
  // table, loaded into its first chain; one for another card is refused, the axis then
  // starts unlearned and the file stays as it is.
  const bool try_state = !prepared_ && !chain_has_state_ && !state_owner_ && any_file(state_files_);
  if (prepared_ && same_properties(prepared_->card(), card)) {
    // The card the configuration describes: its chain was built, and its state loaded, at
    // start-up. Its first sample is at the batch's initial position.
    chain = std::move(prepared_);
    chain->start(card.initial_position_rad);
    has_state = true;
  } else if (builder_ != nullptr) {
    // Off the listener thread: ask once per card, hold the axis until the chain is there. A
    // card the plugin refused is refused again without asking (its answer would not change).
    if (refused_card_ && same_properties(*refused_card_, card)) return Rebuilt::kRefused;
    if (!pending_ || !same_properties(pending_card_, card)) {
      pending_card_ = card;
      pending_loaded_ = std::make_shared<std::atomic<bool>>(false);
      pending_ = builder_->request([this, card, try_state, loaded = pending_loaded_] {
        auto built = build(card);
        if (try_state) {
          try {
            load_learned_state(*built, learned_state_files(card, describe_card(card)));
            *loaded = true;
          } catch (const Error&) {
          }
        }
        return built;
      });
      return Rebuilt::kPending;
    }
    if (!pending_->ready()) return Rebuilt::kPending;
    chain = pending_->take();
    pending_.reset();
    if (!chain) {
      chain_ready_ = false;  // the old chain stays, for the position to carry over from
      refused_card_ = card;
      return Rebuilt::kRefused;
    }
    refused_card_.reset();
    has_state = *pending_loaded_;
    if (try_state && !has_state) ++stats.state_refused;
  } else {
    // A new clock or resolution means new estimator instances (their Axis is fixed).
    // The plugin may refuse an axis the batch checks let through (its own parameter limits
    // against this clock or resolution): never an exception out of the listener thread.
    try {
      chain = build(card);
    } catch (const Error&) {
      chain_ready_ = false;  // the old chain stays, for the position to carry over from
      return Rebuilt::kRefused;
    }
    if (try_state) {
      try {
        load_learned_state(*chain, learned_state_files(card, describe_card(card)));
        has_state = true;
      } catch (const Error&) {
        ++stats.state_refused;
      }
    }
  }
  if (!has_state && !try_state && any_file(state_files_)) {
    ++stats.state_refused;  // the table is the first card's, not this one's
  }
  if (chain_has_state_ && !state_owner_) state_owner_ = std::move(chain_);
  chain_has_state_ = has_state;
  // A card that changed mid-run (not from sequence 0) keeps the axis's position.
  const AxisChain* previous = chain_ ? chain_.get() : state_owner_.get();
  if (started_ && previous != nullptr) chain->carry_over_from(*previous);
  if (builder_ != nullptr && chain_) builder_->dispose(std::move(chain_));
  chain_ = std::move(chain);
  chain_ready_ = true;
  return Rebuilt::kReady;
}

void AxisPipeline::hold(const WireBatch& batch, std::uint32_t status,
                        std::vector<AxisResult>& out) {
  // An invalid batch may not even carry a usable rate for its sample time.
  const double own = static_cast<double>(batch.sequence_number) / batch.rate_hz;
  const double rate_hz = positive(batch.rate_hz) && std::isfinite(own) ? batch.rate_hz
                         : rate_hz_ > 0.0                              ? rate_hz_
                                                                       : 1.0;
  for (std::size_t i = 0; i < specs_.size(); ++i) {
    fill(batch, rate_hz, last_[i], status, out[i]);
  }
}

std::size_t AxisPipeline::stale(std::vector<AxisResult>& out) {
  if (!started_ || stale_ || last_out_.size() != specs_.size()) return 0;
  stale_ = true;
  out = last_out_;
  for (AxisResult& e : out) e.status = (e.status & ~status::kValid) | status::kStale;
  return out.size();
}

std::size_t AxisPipeline::stale(std::vector<msg::Estimate>& out) {
  const std::size_t n = stale(results_);
  if (n > 0) out.resize(n);
  return to_wire(n, out);
}

std::size_t AxisPipeline::process(const WireBatch& batch, HostStats& stats,
                                  std::vector<AxisResult>& out, long long now_ns) {
  const std::size_t n = check_and_estimate(batch, stats, out, now_ns);
  if (n > 0) {
    stale_ = false;
    last_out_.assign(out.begin(), out.begin() + static_cast<std::ptrdiff_t>(n));
  }
  return n;
}

std::size_t AxisPipeline::process(const WireBatch& batch, HostStats& stats,
                                  std::vector<msg::Estimate>& out, long long now_ns) {
  const std::size_t n = process(batch, stats, results_, now_ns);
  out.resize(specs_.size());
  return to_wire(n, out);
}

void AxisPipeline::to_wire(const AxisResult& r, std::size_t i, msg::Estimate& out) const {
  copy_values(r, out);
  out.estimator(labels_[i]);
  out.source_sequence_number(r.source_sequence_number);
  out.sample_time_s(r.sample_time_s);
  out.source_publish_time_ns(r.source_publish_time_ns);
}

std::size_t AxisPipeline::to_wire(std::size_t n, std::vector<msg::Estimate>& out) const {
  for (std::size_t i = 0; i < n; ++i) to_wire(results_[i], i, out[i]);
  return n;
}

std::uint32_t AxisPipeline::lateness(const WireBatch& batch, long long now_ns) noexcept {
  if (now_ns == 0) return 0;
  const double age_ns =
      age_.observe(static_cast<double>(batch.sequence_number) * 1e9 / batch.rate_hz,
                   batch.publish_time_ns, now_ns);
  const double limit_ns = late_after_periods_ * 1e9 / batch.rate_hz;
  return late_after_periods_ > 0.0 && age_ns > limit_ns ? status::kLate : 0;
}

std::size_t AxisPipeline::check_and_estimate(const WireBatch& batch, HostStats& stats,
                                             std::vector<AxisResult>& out, long long now_ns) {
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
    const Rebuilt rebuilt = rebuild(batch, stats);
    if (rebuilt == Rebuilt::kPending) {
      // The chain is being built: the last estimates again (none yet: zeros), not VALID.
      ++stats.starting_batches;
      if (started_) ++refused_since_valid_;
      hold(batch, status::kStarting, out);
      return specs_.size();
    }
    if (rebuilt == Rebuilt::kRefused) {
      // Refused like an invalid batch; with no chain the next batch tries again.
      ++stats.invalid_batches;
      if (started_) ++refused_since_valid_;
      hold(batch, status::kBadInput | status::kInvalidBatch, out);
      return specs_.size();
    }
    if (card_restarted) chain_->start(batch.initial_position_rad);
    age_.restart();  // another card, or its first batch: its sample 0 is learned anew
  } else if (card_restarted) {
    reset = true;
    chain_->start(batch.initial_position_rad);
    age_.restart();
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
  // An old sample still goes through the chain (its events are real, and the next fit needs
  // them), but its estimates must not pass for the present: LATE, VALID cleared.
  const std::uint32_t late = lateness(batch, now_ns);
  if (late != 0) ++stats.late;
  host_status |= late;
  const std::uint32_t keep = late != 0 ? ~status::kValid : ~0u;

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
      fill(batch, rate_hz_, last_[i],
           (status::kBadInput | status::kInvalidBatch | host_status) & keep, out[i]);
      continue;
    }
    last_[i] = e;
    fill(batch, rate_hz_, e, (e.status | host_status) & keep, out[i]);
  }
  return estimates_.size();
}

}  // namespace edgestamp
