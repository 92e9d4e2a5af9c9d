// What a counter card delivers once per controller sample: raw, wrapping registers, exactly
// as hardware latches them. Simulated cards, replayed logs and card drivers (card_abi.h,
// core/card_driver.hpp) all produce RawBatch; RegisterDecoder turns it into the unwrapped
// Sample estimators take.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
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
  // Most events one batch holds (the card's FIFO or register file); 0: not bounded by the
  // card (a replay delivering every event of its log).
  std::size_t fifo_depth = 0;
  // The card applies skip itself and delivers its register file (EDGESTAMP_SAMPLE_*).
  bool delivers_register_file = false;
};

class CounterCard {
 public:
  virtual ~CounterCard() = default;
  virtual const CardProperties& properties() const = 0;
  // Fills the next batch (reusing its storage); false when the source is exhausted, or, if
  // stalled() then says so, when it had no sample in time (a driver-paced card).
  virtual bool next(RawBatch& batch) = 0;
  // After next() returned false: the card is not exhausted but had no sample in time.
  virtual bool stalled() const { return false; }
  // Samples the card delivers in all, where it knows (a simulation's duration, a log).
  virtual std::optional<std::uint64_t> total_samples() const { return std::nullopt; }
  // The card object behind an adapter (an in-tree card run as a driver), else this.
  virtual const CounterCard& underlying() const { return *this; }
  // One line of the card's own counters (a driver's statistics()), empty if it keeps none.
  virtual std::string statistics() const { return {}; }

 protected:
  CounterCard() = default;
  CounterCard(const CounterCard&) = default;
  CounterCard& operator=(const CounterCard&) = default;
};

}  // namespace edgestamp
