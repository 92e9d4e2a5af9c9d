// One axis's way from an event batch to its estimates: checks (sequence, time, the card's
// widths and clock), register decoding and every configured estimator, with the host's
// status bits. No DDS in here, so it is tested directly (tests/dds/test_axis_pipeline.cpp).
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "edgestamp/core/counter_card.hpp"

#include "edgestamp/config/runtime_config.hpp"
#include "edgestamp/core/axis_chain.hpp"
#include "edgestamp/core/learned_state.hpp"
#include "edgestamp/core/plugin_loader.hpp"
#include "edgestamp/dds/axis_result.hpp"
#include "edgestamp/dds/chain_builder.hpp"
#include "edgestamp/dds/sample_age.hpp"
#include "edgestamp/dds/wire_batch.hpp"
#include "edgestamp/msg/edgestamp_types.h"

namespace edgestamp {

struct HostStats {
  std::uint64_t batches = 0;          // received, valid or not
  std::uint64_t estimates = 0;        // written
  std::uint64_t invalid_batches = 0;  // refused: widths, clock, counts (estimates flagged)
  std::uint64_t missing_batches = 0;  // sequence numbers never received
  std::uint64_t duplicates = 0;       // sequence number seen before: dropped
  std::uint64_t out_of_order = 0;     // older than the newest seen: dropped
  std::uint64_t axis_resets = 0;      // continuity lost: decoder and estimators restarted
  std::uint64_t write_failures = 0;
  std::uint64_t stale_axes = 0;       // an axis's batches stopped past the deadline
  std::uint64_t stale_estimates = 0;  // written for those, flagged STALE (not in `estimates`)
  std::uint64_t deadline_misses = 0;  // Fast DDS reports, per axis (per card per period)
  std::uint64_t writers_lost = 0;     // card writers whose liveliness expired
  // Learned state (calibration_file) an axis could not use: a table for another card, or one
  // its estimator refused when the axis's chain was built for a batch's card. The axis starts
  // unlearned then, and the file is kept as it was (not overwritten at the end).
  std::uint64_t state_refused = 0;
  // Held (flagged STARTING, not VALID) while a new card's chain was built off the listener.
  std::uint64_t starting_batches = 0;
  // Batches whose sample instant was older than dds.stale_after_periods when processed: their
  // estimates flagged LATE, not VALID (in `estimates` too).
  std::uint64_t late = 0;
  // Axes whose batches came from two card writers at once (warned once per axis on stderr):
  // the second card's batches are counted as duplicates or out of order.
  std::uint64_t axes_with_two_cards = 0;
  // dds.zero_copy: estimates that found no free sample in the writer's pool and were copied.
  std::uint64_t loans_refused = 0;
};

// The two newest distinct writers (DDS publication handles) of an axis's batches, for the
// host's check that one card publishes each axis.
struct AxisWriters {
  std::array<std::uint8_t, 16> last{};    // the newest batch's writer
  std::array<std::uint8_t, 16> before{};  // the writer before it
  long long last_ns = 0;                  // steady clock of each's newest batch
  long long before_ns = 0;
  bool warned = false;
};

// How long two writers may alternate on one axis and still count as publishing it at once. A
// card that restarts (a new writer) never alternates with its dead predecessor.
inline constexpr long long kTwoCardsWindowNs = 1'000'000'000;

// Notes that the writer with the 16-byte publication handle `writer` sent a batch of `axis`
// at `now_ns`. Two distinct writers alternating on the axis within kTwoCardsWindowNs are two
// cards publishing it: the first time, prints one warning line on stderr naming both and
// returns true (count it); every other call returns false. No allocation but the warning's.
bool note_writer(std::uint32_t axis, const std::uint8_t* writer, long long now_ns,
                 AxisWriters& writers);

// Checks one axis's batches and runs the valid ones through its AxisChain; no DDS in here,
// so it is tested directly.
class AxisPipeline {
 public:
  AxisPipeline(std::uint32_t axis, std::vector<EstimatorConfig> estimators,
               const PluginLibrary& plugin);

  // Builds the chain for the card the configuration describes, before any batch: every
  // estimator checked against that card, and its learned state loaded, bound to `encoder`
  // (encoder_identity() of the axis's card section). Throws Error (at the estimator's entry,
  // or naming the calibration file). A first batch from this card uses it; one from another
  // card gets a chain of its own, without the learned state.
  void prepare(const CardProperties& card, const std::string& encoder);

  // Saves the learned state of the chain that loaded it (calibration_file), atomically and
  // only if something was learned. Returns the files written; throws Error naming a file
  // that could not be saved. Not real-time: call when the axis ends.
  std::size_t save_learned_state();

  std::uint32_t axis() const noexcept { return axis_; }
  const std::vector<EstimatorConfig>& estimators() const noexcept { return specs_; }

  // Chains for new or changed cards are then built on `builder`'s thread, not in process()
  // (the host's real-time path); meanwhile the axis's batches are held, flagged STARTING.
  // Without one (tests, fuzzing) process() builds them itself. `builder` must outlive this.
  void use_builder(ChainBuilder* builder) noexcept { builder_ = builder; }

  // Where estimate i of this axis goes in an estimate frame's list of names (per_period).
  std::vector<std::uint16_t> frame_indices;
  // Who publishes this axis (the host's check for two cards on one axis).
  AxisWriters writers;

  // Flags a batch LATE (not VALID, values kept) when its sample instant is more than
  // `periods` controller periods old when process() is given the time (0: never, the default).
  void flag_late_after(double periods) noexcept { late_after_periods_ = periods; }

  // Fills one estimate per estimator (in configuration order) for `batch`; returns how
  // many (0 for a duplicate or out-of-order batch, which is dropped). `now_ns` (the steady
  // clock the card stamps publish_time_ns with) is when the host took the batch, for its age
  // (sample_age.hpp); 0: not known, no LATE check.
  std::size_t process(const WireBatch& batch, HostStats& stats, std::vector<AxisResult>& out,
                      long long now_ns = 0);
  // The same as wire estimates (per_axis), named by their estimators.
  std::size_t process(const WireBatch& batch, HostStats& stats, std::vector<msg::Estimate>& out,
                      long long now_ns = 0);
  std::size_t process(const msg::EncoderEventBatch& batch, HostStats& stats,
                      std::vector<msg::Estimate>& out, long long now_ns = 0) {
    return process(wire_batch(batch), stats, out, now_ns);
  }

  // The card went silent past its deadline: the last estimates again, flagged STALE and not
  // VALID, once per silence (0 if already stale or never started). The next batch resumes
  // (after a gap, with a reset); a restarted card starts a new run.
  std::size_t stale(std::vector<AxisResult>& out);
  std::size_t stale(std::vector<msg::Estimate>& out);

  // Result i (configuration order) as the wire's msg::Estimate.
  void to_wire(const AxisResult& result, std::size_t i, msg::Estimate& out) const;

 private:
  std::size_t check_and_estimate(const WireBatch& batch, HostStats& stats,
                                 std::vector<AxisResult>& out, long long now_ns);
  std::size_t to_wire(std::size_t n, std::vector<msg::Estimate>& out) const;
  // LATE if the batch's sample is older than late_after_periods_ at `now_ns` (0: unknown).
  std::uint32_t lateness(const WireBatch& batch, long long now_ns) noexcept;
  bool same_card(const WireBatch& batch) const;
  // A new chain for the batch's card; false: the plugin refused its axis (no chain then).
  enum class Rebuilt { kReady, kPending, kRefused };
  Rebuilt rebuild(const WireBatch& batch, HostStats& stats);
  std::unique_ptr<AxisChain> build(const CardProperties& card) const;
  // The state files of this axis's estimators, bound to the card and encoder identity.
  std::vector<LearnedStateFile> learned_state_files(const CardProperties& card,
                                                    const std::string& encoder) const;
  void hold(const WireBatch& batch, std::uint32_t status, std::vector<AxisResult>& out);

  std::uint32_t axis_;
  std::vector<EstimatorConfig> specs_;
  std::vector<std::string> state_files_;      // specs_[i].calibration_file
  std::vector<std::array<char, 32>> labels_;  // specs_[i].spec.name as the wire carries it
  // prepare()'s encoder identity: the tables are then bound to it; without prepare() (an axis
  // the configuration does not describe) to describe_card() of the card that loaded them.
  std::string configured_encoder_;
  const PluginLibrary& plugin_;
  std::unique_ptr<AxisChain> chain_;
  bool chain_ready_ = false;      // chain_ is for the current card (false: the plugin refused it)
  bool chain_has_state_ = false;  // chain_ loaded the state files: it saves them at the end
  std::unique_ptr<AxisChain> prepared_;     // prepare()'s, until a batch of its card comes
  std::unique_ptr<AxisChain> state_owner_;  // a replaced chain that loaded the state files
  ChainBuilder* builder_ = nullptr;
  std::shared_ptr<ChainBuilder::Pending> pending_;  // the chain being built, for pending_card_
  CardProperties pending_card_;
  std::shared_ptr<std::atomic<bool>> pending_loaded_;  // it loaded the state files
  std::optional<CardProperties> refused_card_;         // the plugin refused a chain for this card
  std::vector<Estimate> estimates_;                    // the chain's output for the current batch
  std::vector<Estimate> last_;        // held and republished, flagged, for an invalid batch
  std::vector<AxisResult> last_out_;  // the last estimates written: republished as STALE
  std::vector<AxisResult> results_;   // process() and stale() into msg::Estimate: reused
  bool stale_ = false;
  RawEvent raw_[msg::MAX_BATCH_EVENTS];  // the batch's events, converted from the wire type
  bool started_ = false;
  std::uint64_t last_sequence_ = 0;
  std::uint64_t refused_since_valid_ = 0;  // invalid batches since the last valid one
  std::uint64_t last_ticks_raw_ = 0;
  double rate_hz_ = 0.0;  // of the last card seen, for held estimates
  double late_after_periods_ = 0.0;
  SampleAge age_;  // of the batches of the current run of the card
};

}  // namespace edgestamp
