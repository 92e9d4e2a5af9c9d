// One axis's way from an event batch to its estimates: checks (sequence, time, the card's
// widths and clock), register decoding and every configured estimator, with the host's
// status bits. No DDS in here, so it is tested directly (tests/dds/test_axis_pipeline.cpp).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "edgestamp/config/runtime_config.hpp"
#include "edgestamp/core/axis_chain.hpp"
#include "edgestamp/core/plugin_loader.hpp"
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
};

// Checks one axis's batches and runs the valid ones through its AxisChain; no DDS in here,
// so it is tested directly.
class AxisPipeline {
 public:
  AxisPipeline(std::uint32_t axis, const std::vector<EstimatorConfig>& estimators,
               const PluginLibrary& plugin);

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
  bool rebuild(const WireBatch& batch);
  void hold(const WireBatch& batch, std::uint32_t status, std::vector<msg::Estimate>& out);

  std::uint32_t axis_;
  const std::vector<EstimatorConfig>& specs_;
  const PluginLibrary& plugin_;
  std::unique_ptr<AxisChain> chain_;
  bool chain_ready_ = false;  // chain_ is for the current card (false: the plugin refused it)
  std::vector<Estimate> estimates_;      // the chain's output for the current batch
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
