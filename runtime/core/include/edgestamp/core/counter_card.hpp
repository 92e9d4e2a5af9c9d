// What a counter card delivers once per controller sample: raw, wrapping registers, exactly
// as hardware latches them. Simulated cards, replayed logs and (later) real drivers all
// produce RawBatch; RegisterDecoder turns it into the unwrapped Sample estimators take.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "edgestamp/core/register_decoder.hpp"

namespace edgestamp {

// Ground truth at a sample instant, where the source knows it (simulator, truth CSV).
struct TruthSample {
  double position_rad;
  double velocity_rad_s;
  double acceleration_rad_s2;
};

struct RawBatch {
  std::uint64_t sequence = 0;          // sample number k, from 0
  double t_s = 0.0;                    // sample time since the first sample
  std::uint64_t sample_ticks_raw = 0;  // time-stamp register at the sample instant
  std::uint64_t sample_count_raw = 0;  // counter register at the sample instant
  std::vector<RawEvent> events;        // latched since the previous sample, oldest first
  std::uint32_t overflow_count = 0;    // events the FIFO dropped (oldest first)
  std::uint32_t sample_flags = 0;      // EDGESTAMP_SAMPLE_* (register file from hardware skip)
  std::uint32_t card_skip = 0;         // the skip the card applied, with a register file
  std::optional<TruthSample> truth;
};

// Fixed properties of a card's axis, needed to decode and scale its batches.
struct CardProperties {
  double clock_hz = 20e6;
  double rate_hz = 1e3;
  double counts_per_rev = 400.0;
  RegisterWidths widths;
  double initial_position_rad = 0.0;  // position of the first sample's (decoded) count
};

class CounterCard {
 public:
  virtual ~CounterCard() = default;
  virtual const CardProperties& properties() const = 0;
  // Fills the next batch (reusing its storage); false when the source is exhausted.
  virtual bool next(RawBatch& batch) = 0;

 protected:
  CounterCard() = default;
  CounterCard(const CounterCard&) = default;
  CounterCard& operator=(const CounterCard&) = default;
};

}  // namespace edgestamp
