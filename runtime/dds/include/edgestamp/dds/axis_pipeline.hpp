// One axis's way from an event batch to its estimates: checks (sequence, time, the card's
// widths and clock), register decoding and every configured estimator, with the host's
// status bits. No DDS in here, so it is tested directly (tests/dds/test_axis_pipeline.cpp).
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "edgestamp/core/counter_card.hpp"

#include "edgestamp/config/runtime_config.hpp"
#include "edgestamp/core/axis_chain.hpp"
#include "edgestamp/core/plugin_loader.hpp"
#include "edgestamp/dds/chain_builder.hpp"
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
};

// Checks one axis's batches and runs the valid ones through its AxisChain; no DDS in here,
// so it is tested directly.
class AxisPipeline {
 public:
  AxisPipeline(std::uint32_t axis, std::vector<EstimatorConfig> estimators,
               const PluginLibrary& plugin);

  // Builds the chain for the card the configuration describes, before any batch: every
  // estimator checked against that card, and its learned state loaded. Throws Error (at the
  // estimator's entry, or naming the calibration file). A first batch from this card uses
  // it; one from another card gets a chain of its own, without the learned state.
  void prepare(const CardProperties& card);

  // Saves the learned state of the chain that loaded it (calibration_file), atomically and
  // only if something was learned. Returns the files written; throws Error naming a file
  // that could not be saved. Not real-time: call when the axis ends.
  std::size_t save_learned_state();

  const std::vector<EstimatorConfig>& estimators() const noexcept { return specs_; }

  // Chains for new or changed cards are then built on `builder`'s thread, not in process()
  // (the host's real-time path); meanwhile the axis's batches are held, flagged STARTING.
  // Without one (tests, fuzzing) process() builds them itself. `builder` must outlive this.
  void use_builder(ChainBuilder* builder) noexcept { builder_ = builder; }

  // Where estimate i of this axis goes in an estimate frame's list of names (per_period).
  std::vector<std::uint16_t> frame_indices;

  // Fills one estimate per estimator (in configuration order) for `batch`; returns how
  // many (0 for a duplicate or out-of-order batch, which is dropped).
  std::size_t process(const WireBatch& batch, HostStats& stats, std::vector<msg::Estimate>& out);
  std::size_t process(const msg::EncoderEventBatch& batch, HostStats& stats,
                      std::vector<msg::Estimate>& out) {
    return process(wire_batch(batch), stats, out);
  }

  // The card went silent past its deadline: the last estimates again, flagged STALE and not
  // VALID, once per silence (0 if already stale or never started). The next batch resumes
  // (after a gap, with a reset); a restarted card starts a new run.
  std::size_t stale(std::vector<msg::Estimate>& out);

 private:
  std::size_t check_and_estimate(const WireBatch& batch, HostStats& stats,
                                 std::vector<msg::Estimate>& out);
  bool same_card(const WireBatch& batch) const;
  // A new chain for the batch's card; false: the plugin refused its axis (no chain then).
  enum class Rebuilt { kReady, kPending, kRefused };
  Rebuilt rebuild(const WireBatch& batch, HostStats& stats);
  std::unique_ptr<AxisChain> build(const CardProperties& card) const;
  void hold(const WireBatch& batch, std::uint32_t status, std::vector<msg::Estimate>& out);

  std::uint32_t axis_;
  std::vector<EstimatorConfig> specs_;
  std::vector<std::string> state_files_;  // specs_[i].calibration_file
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
  std::vector<Estimate> last_;           // held and republished, flagged, for an invalid batch
  std::vector<msg::Estimate> last_out_;  // the last estimates written: republished as STALE
  bool stale_ = false;
  RawEvent raw_[msg::MAX_BATCH_EVENTS];  // the batch's events, converted from the wire type
  bool started_ = false;
  std::uint64_t last_sequence_ = 0;
  std::uint64_t refused_since_valid_ = 0;  // invalid batches since the last valid one
  std::uint64_t last_ticks_raw_ = 0;
  double rate_hz_ = 0.0;  // of the last card seen, for held estimates
};

}  // namespace edgestamp
