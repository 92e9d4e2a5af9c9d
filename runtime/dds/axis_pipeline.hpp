// One axis's way from an event batch to its estimates: checks (sequence, time, the card's
// widths and clock), register decoding and every configured estimator, with the host's
// status bits. No DDS in here, so it is tested directly (tests/dds/test_axis_pipeline.cpp).
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "edgestamp/msg/edgestamp_types.h"
#include "edgestamp/runtime/plugin_loader.hpp"
#include "edgestamp/runtime/register_decoder.hpp"
#include "runtime_config.hpp"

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

// Checks and runs one axis's batches; no DDS in here, so it is tested directly.
class AxisPipeline {
 public:
  AxisPipeline(std::uint32_t axis, const std::vector<EstimatorEntry>& estimators,
               const PluginLibrary& plugin);

  // Fills one estimate per estimator (in configuration order) for `batch`; returns how
  // many (0 for a duplicate or out-of-order batch, which is dropped).
  std::size_t process(const msg::EncoderEventBatch& batch, HostStats& stats,
                      std::vector<msg::Estimate>& out);

  // The card went silent past its deadline: the last estimates again, flagged STALE and not
  // VALID, once per silence (0 if already stale or never started). The next batch resumes
  // (after a gap, with a reset); a restarted card starts a new run.
  std::size_t stale(std::vector<msg::Estimate>& out);

 private:
  std::size_t check_and_estimate(const msg::EncoderEventBatch& batch, HostStats& stats,
                                 std::vector<msg::Estimate>& out);
  bool same_card(const msg::EncoderEventBatch& batch) const;
  // false: the plugin refused the batch's axis (no estimators then).
  bool restart(const msg::EncoderEventBatch& batch, const PluginLibrary* plugin);
  void hold(const msg::EncoderEventBatch& batch, std::uint32_t status,
            std::vector<msg::Estimate>& out);

  std::uint32_t axis_;
  const std::vector<EstimatorEntry>& specs_;
  const PluginLibrary& plugin_;
  std::vector<std::unique_ptr<Estimator>> estimators_;
  std::vector<Estimate> last_;           // held and republished, flagged, for an invalid batch
  std::vector<msg::Estimate> last_out_;  // the last estimates written: republished as STALE
  bool stale_ = false;
  std::unique_ptr<RegisterDecoder> decoder_;
  std::vector<Event> events_;
  bool started_ = false;
  std::uint64_t last_sequence_ = 0;
  std::uint64_t refused_since_valid_ = 0;  // invalid batches since the last valid one
  std::uint64_t last_ticks_raw_ = 0;
  std::uint64_t last_count_raw_ = 0;
  std::int64_t last_count_ = 0;
  double rad_per_count_ = 0.0;
  double position_offset_rad_ = 0.0;
  double clock_hz_ = 0.0;
  double rate_hz_ = 0.0;
  double counts_per_rev_ = 0.0;
  unsigned counter_bits_ = 0;
  unsigned timestamp_bits_ = 0;
};

}  // namespace edgestamp
